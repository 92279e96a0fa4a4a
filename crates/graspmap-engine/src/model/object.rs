//! The rigid object: its inertial parameters and, optionally, its shape.
//! Masses kg, inertias kg·m², lengths m in the object frame (origin at the
//! CoM, axes along the principal axes).

use nalgebra::Vector2;

use super::error::{finite, non_negative, positive, Field, ModelError, Polygon};

/// The rigid object the arms hold.
#[derive(Debug, Clone, PartialEq)]
pub struct Object {
    pub(crate) mass: f64,
    pub(crate) ixx: f64,
    pub(crate) iyy: f64,
    pub(crate) izz: f64,
    pub(crate) outline: Option<Vec<Vector2<f64>>>,
    pub(crate) holes: Vec<Vec<Vector2<f64>>>,
}

/// What [`Object::new`] checks and builds an object from.
#[derive(Debug, Clone, PartialEq)]
pub struct ObjectSpec {
    /// Mass, kg: finite, at least [`super::MIN_POSITIVE`].
    pub mass: f64,
    /// Principal moment of inertia about the CoM's x axis, kg·m²: finite,
    /// at least 0.
    pub ixx: f64,
    /// About the y axis, kg·m²: finite, at least 0.
    pub iyy: f64,
    /// About the z axis (normal to the plane; the only one the planar
    /// dynamics uses), kg·m²: finite, at least 0.
    pub izz: f64,
    /// The outline in the object frame, m: at least 3 finite vertices, or
    /// `None`. Whether it is a simple polygon is the caller's to check
    /// ([`crate::geometry::first_self_intersection`]): the index does not use it.
    pub outline: Option<Vec<Vector2<f64>>>,
    /// Holes inside the outline (only with an outline), each at least 3
    /// finite vertices in the object frame, m.
    pub holes: Vec<Vec<Vector2<f64>>>,
}

/// At least three vertices, each finite.
fn polygon(polygon: Polygon, vertices: &[Vector2<f64>]) -> Result<(), ModelError> {
    for (vertex, v) in vertices.iter().enumerate() {
        for (coordinate, x) in v.iter().enumerate() {
            let field = Field::Vertex {
                polygon,
                vertex,
                coordinate,
            };
            finite(field, *x)?;
        }
    }
    if vertices.len() < 3 {
        return Err(ModelError::TooFewVertices {
            polygon,
            vertices: vertices.len(),
        });
    }
    Ok(())
}

impl Object {
    /// The object of `spec`, or the first rule of [`ObjectSpec`] it breaks.
    pub fn new(spec: ObjectSpec) -> Result<Self, ModelError> {
        positive(Field::ObjectMass, spec.mass)?;
        non_negative(Field::ObjectIxx, spec.ixx)?;
        non_negative(Field::ObjectIyy, spec.iyy)?;
        non_negative(Field::ObjectIzz, spec.izz)?;
        if let Some(outline) = &spec.outline {
            polygon(Polygon::Outline, outline)?;
        } else if !spec.holes.is_empty() {
            return Err(ModelError::HolesWithoutOutline);
        }
        for (h, hole) in spec.holes.iter().enumerate() {
            polygon(Polygon::Hole(h), hole)?;
        }
        Ok(Self {
            mass: spec.mass,
            ixx: spec.ixx,
            iyy: spec.iyy,
            izz: spec.izz,
            outline: spec.outline,
            holes: spec.holes,
        })
    }
    /// Mass, kg.
    pub fn mass(&self) -> f64 {
        self.mass
    }
    /// Principal moments of inertia about the CoM `(ixx, iyy, izz)`, kg·m².
    pub fn inertia(&self) -> [f64; 3] {
        [self.ixx, self.iyy, self.izz]
    }
    /// The principal moment of inertia normal to the plane, kg·m².
    pub fn izz(&self) -> f64 {
        self.izz
    }
    /// The outline in the object frame, m, if one was given.
    pub fn outline(&self) -> Option<&[Vector2<f64>]> {
        self.outline.as_deref()
    }
    /// The holes in the object frame, m.
    pub fn holes(&self) -> &[Vec<Vector2<f64>>] {
        &self.holes
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square(scale: f64) -> Vec<Vector2<f64>> {
        [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
            .iter()
            .map(|&(x, y)| Vector2::new(x, y) * scale)
            .collect()
    }

    fn spec() -> ObjectSpec {
        ObjectSpec {
            mass: 5.0,
            ixx: 0.04,
            iyy: 0.25,
            izz: 0.3,
            outline: Some(square(0.4)),
            holes: vec![square(0.1)],
        }
    }

    #[test]
    fn an_object_has_a_positive_mass_and_non_negative_inertias() {
        assert!(Object::new(spec()).is_ok());
        let mut light = spec();
        light.mass = 0.0;
        assert_eq!(
            Object::new(light),
            Err(ModelError::TooSmall(Field::ObjectMass, 0.0))
        );
        for (field, set) in [
            (
                Field::ObjectIxx,
                (|s: &mut ObjectSpec| s.ixx = -0.1) as fn(&mut ObjectSpec),
            ),
            (Field::ObjectIyy, |s| s.iyy = -0.1),
            (Field::ObjectIzz, |s| s.izz = -0.1),
        ] {
            let mut s = spec();
            set(&mut s);
            assert_eq!(Object::new(s), Err(ModelError::Negative(field, -0.1)));
        }
    }

    #[test]
    fn polygons_have_three_finite_vertices_and_holes_need_an_outline() {
        let mut thin = spec();
        thin.holes[0].truncate(2);
        assert_eq!(
            Object::new(thin),
            Err(ModelError::TooFewVertices {
                polygon: Polygon::Hole(0),
                vertices: 2
            })
        );
        let mut broken = spec();
        broken.outline.as_mut().expect("given")[2].x = f64::NAN;
        assert!(matches!(
            Object::new(broken),
            Err(ModelError::NotFinite(
                Field::Vertex {
                    polygon: Polygon::Outline,
                    vertex: 2,
                    coordinate: 0
                },
                _
            ))
        ));
        let mut holes_only = spec();
        holes_only.outline = None;
        assert_eq!(
            Object::new(holes_only),
            Err(ModelError::HolesWithoutOutline)
        );
        let mut plain = spec();
        plain.outline = None;
        plain.holes.clear();
        assert!(Object::new(plain).is_ok());
    }
}
