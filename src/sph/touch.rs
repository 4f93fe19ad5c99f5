//! Liquid blocks that fill up to the faces of a flat shell (`touch`): the block's face towards
//! the shell's mid-plane is moved onto the shell's face on that side, z_m ∓ t/2, so that the
//! liquid meets the shell at the contact distance for every thickness t and a thickness scan
//! compares like with like. Along z the block is filled with ⌊L/dx⌋ layers stretched to its
//! height ([`crate::geom::lattice::fill_box_fitted`]): the outer layers lie half a layer
//! spacing inside both faces, so the initial contact gap (half a layer spacing minus the
//! particle radius dx/2) is at most dx/(2n) for n layers, and the floor of the tank stays
//! where it was.

use crate::scene::schema::{BoxSpec, Part, Scene, SphPart};

/// Mid-plane height and half thickness of the flat shell part `name` (a rectangle or a
/// circle mesh, both in a plane z = const); None for another part or mesh.
pub fn shell_faces(scene: &Scene, name: &str) -> Option<(f64, f64)> {
    scene.parts.iter().find_map(|p| match p {
        Part::Shell(s) if s.name == name => {
            let z = match (&s.mesh.rectangle, &s.mesh.circle) {
                (Some(r), _) => *r.origin.get(2)?,
                (None, Some(c)) => *c.centre.get(2)?,
                _ => return None,
            };
            Some((z, 0.5 * s.thickness))
        }
        _ => None,
    })
}

/// The box of the block with `touch` applied (the region's box without it). A block whose
/// middle lies below the shell's plane ends at its lower face, one above it starts at its
/// upper face.
pub fn block_box(scene: &Scene, b: &SphPart) -> BoxSpec {
    let mut bx = b.region.box_.clone();
    let flat = b.touch.as_deref().and_then(|n| shell_faces(scene, n));
    if let (Some((z, half)), 3) = (flat, bx.min.len().min(bx.max.len())) {
        if 0.5 * (bx.min[2] + bx.max[2]) < z {
            bx.max[2] = z - half;
        } else {
            bx.min[2] = z + half;
        }
    }
    bx
}
