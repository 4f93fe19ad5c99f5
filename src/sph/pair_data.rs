//! What a pair term reads of its neighbour, packed per particle in cell order: one record
//! (for a liquid neighbour in 3-D, one 64-byte cache line in f64, half of one in f32) instead of
//! six arrays, with the quotients p/ρ² and m/ρ computed once per particle instead of once per
//! pair. Densities are stored as ρ − ρ_ref (ρ_ref = 0 in f64, so those records hold ρ itself).

use super::pair_real::PairReal;

/// A liquid neighbour at the predicted state.
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct LiquidNeighbour<const D: usize, T: PairReal = f64> {
    pub v: [T; D],
    /// ρ − ρ_ref.
    pub rho: T,
    pub mass: T,
    /// p / max(ρ, ρ_floor)²: below the floor's density the pressure is the floor's and so is
    /// the density it is divided by, bounded by the liquid's at the floor whatever the spray
    /// does (docs/sph.md, "Cavitated particles' volumes").
    pub p_rho2: T,
    pub c: T,
    /// m / max(ρ, ρ_floor): a cavitated particle counts with its volume at the cavitation
    /// floor's density (docs/sph.md, "Cavitated particles' volumes").
    pub vol: T,
    _align: [T::Align; 0],
}

impl<const D: usize, T: PairReal> LiquidNeighbour<D, T> {
    pub fn new(
        v: [f64; D],
        rho: f64,
        rho_ref: f64,
        mass: f64,
        p: f64,
        c: f64,
        rho_floor: f64,
    ) -> Self {
        let rho_v = rho.max(rho_floor);
        LiquidNeighbour {
            v: v.map(T::of),
            rho: T::of(rho - rho_ref),
            mass: T::of(mass),
            p_rho2: T::of(p / (rho_v * rho_v)),
            c: T::of(c),
            vol: T::of(mass / rho_v),
            _align: [],
        }
    }
}

/// A wall neighbour with its extrapolated state.
#[derive(Debug, Clone, Copy)]
#[repr(C)]
pub struct WallNeighbour<const D: usize, T: PairReal = f64> {
    /// Prescribed velocity (continuity).
    pub v: [T; D],
    /// No-slip velocity 2 v_w − ṽ (viscous terms).
    pub vv: [T; D],
    /// ρ − ρ_ref.
    pub rho: T,
    /// ρ V_w.
    pub mass: T,
    /// p / ρ².
    pub p_rho2: T,
}

impl<const D: usize, T: PairReal> WallNeighbour<D, T> {
    pub fn new(v: [f64; D], vv: [f64; D], p: f64, rho: f64, rho_ref: f64, volume: f64) -> Self {
        WallNeighbour {
            v: v.map(T::of),
            vv: vv.map(T::of),
            rho: T::of(rho - rho_ref),
            mass: T::of(rho * volume),
            p_rho2: T::of(p / (rho * rho)),
        }
    }
}
