//! Pure CPU math: the gradient function, the projector and bounding volumes.
//!
//! Everything here has an f64 reference so that GPU results can be checked
//! against it; where the shader computes in f32, an f32 mirror of the GLSL
//! sits beside the reference.

pub mod adjacency;
pub mod bounds;
pub mod eigen;
pub mod fast_hash;
pub mod frames;
pub mod gradient;
pub mod hull;
pub mod metric;
pub mod obb_exact;
pub mod obb_search;
pub mod projector;
mod quickhull;
pub mod stability;
