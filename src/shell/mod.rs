//! Shell FEM: Belytschko–Lin–Tsay co-rotational quads with through-thickness Gauss points,
//! lumped mass and the driver's kick–drift–kick step.
//!
//! This slice is elastic (plane stress, from [`crate::material::Elastic`]); plasticity,
//! damage, erosion, the thickness update and the warping correction come later.

pub mod element;
pub mod mesh;
pub mod part;

pub use part::{ShellPart, ShellSpec};

use crate::material::Elastic;
use crate::scene::schema::{Material, Part as ScenePart, Scene};
use crate::sim::part::Part;

/// One part per `[[part]] kind = "shell"` of a validated scene.
pub fn build(scene: &Scene) -> Vec<Box<dyn Part>> {
    let mut out: Vec<Box<dyn Part>> = Vec::new();
    for p in &scene.parts {
        let ScenePart::Shell(s) = p else { continue };
        let Some(Material::Elastic(m)) = scene.material(&s.material) else {
            unreachable!("validated: every shell part names an elastic material")
        };
        let elastic = Elastic::new(m.young, m.poisson).expect("validated: E > 0 and −1 < ν < 0.5");
        let r = &s.mesh.rectangle;
        let grid = mesh::RectangleGrid {
            origin: [r.origin[0], r.origin[1], r.origin[2]],
            size: [r.size[0], r.size[1]],
            cells: [r.cells[0], r.cells[1]],
        };
        out.push(Box::new(ShellPart::new(ShellSpec {
            name: &s.name,
            elastic,
            density: m.density,
            thickness: s.thickness,
            layers: s.layers,
            hourglass: s.hourglass,
            grid,
            boundary: s.boundary,
            pressure: s.pressure.clone(),
            damping: s.damping,
        })));
    }
    out
}
