//! The colour map of the grasp map: viridis, a perceptually ordered map
//! (dark violet for low values through teal to yellow for high ones) that
//! reads in grey scale and for the common colour-vision deficiencies.
//!
//! Hand-coded as nine stops of matplotlib's viridis (the published values at
//! `0, 1/8, …, 1`), linearly interpolated in sRGB: ten lines of data do not
//! earn a crate.

/// Viridis at `0, 1/8, …, 1`, sRGB.
const VIRIDIS: [[u8; 3]; 9] = [
    [0x44, 0x01, 0x54],
    [0x48, 0x28, 0x78],
    [0x3e, 0x49, 0x89],
    [0x31, 0x68, 0x8e],
    [0x26, 0x82, 0x8e],
    [0x1f, 0x9e, 0x89],
    [0x35, 0xb7, 0x79],
    [0x6e, 0xce, 0x58],
    [0xfd, 0xe7, 0x25],
];

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub [u8; 3]);

impl Rgb {
    /// The colour as SVG writes it, `#rrggbb`.
    pub fn hex(self) -> String {
        let [r, g, b] = self.0;
        format!("#{r:02x}{g:02x}{b:02x}")
    }
}

/// Viridis at `s` in `[0, 1]` (clamped; NaN reads as 0).
pub fn viridis(s: f64) -> Rgb {
    let s = if s.is_nan() { 0.0 } else { s.clamp(0.0, 1.0) };
    let scaled = s * (VIRIDIS.len() - 1) as f64;
    let i = (scaled.floor() as usize).min(VIRIDIS.len() - 2);
    let f = scaled - i as f64;
    let (a, b) = (VIRIDIS[i], VIRIDIS[i + 1]);
    let mix = |k: usize| (f64::from(a[k]) + f * (f64::from(b[k]) - f64::from(a[k]))).round() as u8;
    Rgb([mix(0), mix(1), mix(2)])
}

/// The colour of band `k` of `bands` (its middle on the map).
pub fn band_colour(k: usize, bands: usize) -> Rgb {
    if bands <= 1 {
        return viridis(0.5);
    }
    viridis((k as f64 + 0.5) / bands as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_ends_of_viridis_are_its_published_violet_and_yellow() {
        assert_eq!(viridis(0.0).hex(), "#440154");
        assert_eq!(viridis(1.0).hex(), "#fde725");
        assert_eq!(viridis(0.5).hex(), "#26828e");
    }

    #[test]
    fn viridis_gets_lighter_as_the_value_grows() {
        // Perceptual order: the luma rises monotonically along the map.
        let luma = |c: Rgb| {
            let [r, g, b] = c.0;
            0.2126 * f64::from(r) + 0.7152 * f64::from(g) + 0.0722 * f64::from(b)
        };
        let mut last = -1.0;
        for i in 0..=100 {
            let l = luma(viridis(f64::from(i) / 100.0));
            assert!(l >= last - 0.5, "luma falls at {i}: {l} after {last}");
            last = l;
        }
    }

    #[test]
    fn values_outside_the_unit_interval_take_the_nearest_end() {
        assert_eq!(viridis(-3.0), viridis(0.0));
        assert_eq!(viridis(7.0), viridis(1.0));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
    }
}
