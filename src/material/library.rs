//! Named shell materials, with the data of the membrane-rupture study (docs/membrane_rupture.md).

use super::damage::Lemaitre;
use super::elastic::Elastic;
use super::hardening::Swift;
use super::plasticity::VonMises;

/// How the undamaged material responds.
#[derive(Debug, Clone, PartialEq)]
pub enum Behaviour {
    /// Elastic only: no plasticity state or return mapping.
    Elastic(Elastic),
    VonMises(VonMises),
}

/// A material for shell integration points.
#[derive(Debug, Clone, PartialEq)]
pub struct ShellMaterial {
    pub name: &'static str,
    /// kg/m³.
    pub density: f64,
    pub behaviour: Behaviour,
    /// `None`: no damage state is kept.
    pub damage: Option<Lemaitre>,
}

impl ShellMaterial {
    pub fn elastic(&self) -> &Elastic {
        match &self.behaviour {
            Behaviour::Elastic(e) => e,
            Behaviour::VonMises(m) => m.elastic(),
        }
    }

    /// √(E/(ρ(1 − ν²))), for the shell's stable step.
    pub fn plate_wave_speed(&self) -> f64 {
        self.elastic().plate_wave_speed(self.density)
    }
}

/// The names [`by_name`] knows.
pub const NAMES: [&str; 2] = ["xc38", "iron"];

pub fn by_name(name: &str) -> Option<ShellMaterial> {
    match name {
        "xc38" => Some(xc38()),
        "iron" => Some(iron()),
        _ => None,
    }
}

/// XC38 steel, the seed's membrane: ρ 7860, E 200 GPa, ν 0.33 (seed Table 2); Swift hardening
/// from σ_y0 = 166.5 MPa (the seed's elastic limit) with K = 1186.4 MPa, n = 0.219 (SAE 1038
/// data); Lemaitre damage [`Lemaitre::XC38`].
pub fn xc38() -> ShellMaterial {
    let swift = Swift::new(166.5e6, 1186.4e6, 0.219).expect("valid XC38 hardening");
    ShellMaterial {
        name: "xc38",
        density: 7860.0,
        behaviour: Behaviour::VonMises(
            VonMises::new(200e9, 0.33, swift.into()).expect("valid XC38"),
        ),
        damage: Some(Lemaitre::XC38),
    }
}

/// Iron, the seed's channel walls: ρ 7860, E 200 GPa, ν 0.33, perfectly elastic (seed Table 2).
pub fn iron() -> ShellMaterial {
    ShellMaterial {
        name: "iron",
        density: 7860.0,
        behaviour: Behaviour::Elastic(Elastic::new(200e9, 0.33).expect("valid iron")),
        damage: None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::material::hardening::{Hardening, HardeningLaw};

    #[test]
    fn xc38_data() {
        let m = xc38();
        assert_eq!(m.density, 7860.0);
        let Behaviour::VonMises(vm) = &m.behaviour else {
            panic!("XC38 is elasto-plastic")
        };
        assert_eq!(vm.elastic().young(), 200e9);
        assert_eq!(vm.elastic().poisson(), 0.33);
        let Hardening::Swift(s) = vm.hardening() else {
            panic!("XC38 hardens by Swift's law")
        };
        assert_eq!(
            (s.initial_yield(), s.k(), s.n()),
            (166.5e6, 1186.4e6, 0.219)
        );
        // ε_0 = (166.5/1186.4)^(1/0.219) = 1.27602e-4.
        assert!((s.eps0() / 1.27602e-4 - 1.0).abs() < 1e-5, "{}", s.eps0());
        assert!((vm.hardening().yield_stress(0.0) / 166.5e6 - 1.0).abs() < 1e-14);
        let d = m.damage.unwrap();
        assert_eq!(
            (d.eps_d, d.eps_r, d.d_c, d.tau_c, d.a),
            (0.0, 0.56, 0.22, 1e-6, 1.0)
        );
        assert!(d.validate().is_ok());
        assert!((m.plate_wave_speed() - 5343.68).abs() < 0.01);
    }

    #[test]
    fn names_resolve() {
        for n in NAMES {
            assert_eq!(by_name(n).unwrap().name, n);
        }
        assert!(by_name("unobtainium").is_none());
        assert!(iron().damage.is_none());
    }
}
