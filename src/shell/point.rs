//! What a through-thickness point does with its strain increment: elastic, elasto-plastic, or
//! elasto-plastic with damage. The model is a type parameter of the element kernel, so a part
//! picks it once (outside the element loop) and an elastic shell compiles to the elastic
//! update alone: no plastic or damage state exists for it and no flag is tested per point.

use serde::{Deserialize, Serialize};

use super::element::PointStress;
use crate::material::{DamageState, Elastic, Lemaitre, PointState, VonMises};

/// The result of one point update that the element needs besides the stress.
#[derive(Debug, Clone, Copy, Default)]
pub struct PointOut {
    /// Δε_zz of the plane-stress condition (0 where the thickness is kept).
    pub deps_zz: f64,
    /// Plastic dissipation per unit volume over the step, σ·Δε^p = (1 − D) σ_y Δp.
    pub plastic_work: f64,
    /// D ≥ D_c after the step.
    pub failed: bool,
}

pub trait PointModel: Sync {
    /// History of one point beyond its acting stress (zero-sized for elasticity).
    type State: Copy + Default + Send + Sync;
    /// Whether the element tracks dissipation, failed points and the thickness (from Δε_zz).
    /// The elastic model does not: its strains are small (ν ε/(1 − ν) of thinning), and this
    /// keeps elastic results bit-identical to the elastic slice's.
    const INELASTIC: bool;

    fn elastic(&self) -> &Elastic;

    /// Advances one point by the in-plane increment `de` = [Δε_xx, Δε_yy, Δγ_xy] and the
    /// transverse shear stress increment `dtau` (elastic, κG Δγ), writing the acting stress
    /// into `s`.
    fn update(
        &self,
        state: &mut Self::State,
        s: &mut PointStress,
        de: [f64; 3],
        dtau: [f64; 2],
        dt: f64,
    ) -> PointOut;
}

/// Linear elasticity, incremental in the co-rotational frame.
#[derive(Debug, Clone, Copy)]
pub struct ElasticPoint(pub Elastic);

impl PointModel for ElasticPoint {
    type State = ();
    const INELASTIC: bool = false;

    #[inline]
    fn elastic(&self) -> &Elastic {
        &self.0
    }

    #[inline(always)]
    fn update(
        &self,
        _: &mut (),
        s: &mut PointStress,
        de: [f64; 3],
        dtau: [f64; 2],
        _: f64,
    ) -> PointOut {
        let ds = self.0.stress(de);
        s[0] += ds[0];
        s[1] += ds[1];
        s[2] += ds[2];
        s[3] += dtau[0];
        s[4] += dtau[1];
        PointOut::default()
    }
}

/// Plane-stress von Mises plasticity; transverse shear stays elastic (it carries no yield
/// surface in a Mindlin shell section, as in LS-DYNA's shell plasticity).
#[derive(Debug, Clone)]
pub struct PlasticPoint(pub VonMises);

impl PointModel for PlasticPoint {
    type State = PointState;
    const INELASTIC: bool = true;

    #[inline]
    fn elastic(&self) -> &Elastic {
        self.0.elastic()
    }

    #[inline(always)]
    fn update(
        &self,
        st: &mut PointState,
        s: &mut PointStress,
        de: [f64; 3],
        dtau: [f64; 2],
        _: f64,
    ) -> PointOut {
        let up = self.0.update(st, de);
        s[0] = up.stress[0];
        s[1] = up.stress[1];
        s[2] = up.stress[2];
        s[3] += dtau[0];
        s[4] += dtau[1];
        PointOut {
            deps_zz: up.deps_zz,
            plastic_work: up.dp * st.yield_stress(),
            failed: false,
        }
    }
}

/// History of a damaged point: plasticity and damage act on the effective stress, so the
/// effective transverse shear is kept too.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct DamagedState {
    pub plastic: PointState,
    pub damage: DamageState,
    pub shear: [f64; 2],
}

/// Von Mises plasticity with Lemaitre damage: σ = (1 − D) σ̃ on every stress component.
#[derive(Debug, Clone)]
pub struct DamagedPoint {
    pub plasticity: VonMises,
    pub damage: Lemaitre,
}

impl PointModel for DamagedPoint {
    type State = DamagedState;
    const INELASTIC: bool = true;

    #[inline]
    fn elastic(&self) -> &Elastic {
        self.plasticity.elastic()
    }

    #[inline(always)]
    fn update(
        &self,
        st: &mut DamagedState,
        s: &mut PointStress,
        de: [f64; 3],
        dtau: [f64; 2],
        dt: f64,
    ) -> PointOut {
        use crate::material::DamageLaw;
        let up = self.plasticity.update(&mut st.plastic, de);
        let nu = self.plasticity.elastic().poisson();
        let d = self.damage.update(&mut st.damage, nu, up.stress, up.dp, dt);
        st.shear[0] += dtau[0];
        st.shear[1] += dtau[1];
        let f = 1.0 - d;
        *s = [
            f * up.stress[0],
            f * up.stress[1],
            f * up.stress[2],
            f * st.shear[0],
            f * st.shear[1],
        ];
        PointOut {
            deps_zz: up.deps_zz,
            plastic_work: f * up.dp * st.plastic.yield_stress(),
            failed: self.damage.is_failed(d),
        }
    }
}
