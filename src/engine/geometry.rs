//! Planar polygons.
