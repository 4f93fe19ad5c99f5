//! Bond-based peridynamics (PMB): a solid of particles joined by bonds within a horizon δ.
//!
//! Bond ξ = x0_j − x0_i, stretch s = (|ξ + η| − |ξ|)/|ξ|, pairwise force density f = c s μ ê,
//! μ ∈ {0, 1} irreversible (0 once s > s0); particle i feels Σ_j f V_j β_ij with β the
//! quadrature factor of [`Quadrature`] (1, or a partial-volume fraction at the horizon edge).
//! Families are built once from the reference lattice and stored CSR with a broken flag per
//! bond; each bond is evaluated from both ends, so the parallel force pass writes only the
//! particle it owns. Time stepping is velocity Verlet.

pub mod bed;
pub mod body;
pub mod cases;
pub mod hencky;
pub mod material;
pub mod membrane;
pub mod part;
pub mod surface;

pub use body::{Body, Families, Quadrature, box_points, plate_points};
pub use cases::{Branching, BranchingSpec, PeriReport, bench_plate, bench_run, bench_step};
pub use hencky::{ConvergenceRow, HenckyRun, HenckySpec, hencky_convergence, observed_orders};
pub use material::Pmb;
pub use membrane::Membrane;
pub use part::PeriPart;
pub use surface::{Dim, Surface};
