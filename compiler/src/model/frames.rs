//! Named frames: frames fixed to a link (or the base) at a constant origin, listed after the
//! link frames in `FrameKinematics::FRAMES` and usable as task targets by name.

use super::ctx::Ctx;
use super::expr::did_you_mean;
use super::{Elem, NamedFrame};
use crate::diag::Diagnostic;
use crate::parse::ast;

/// The frame name of each joint as `FRAMES` lists it: its link's name, or the joint's own for a
/// joint without a link.
fn link_frame_names(f: &ast::ModelFile, link_of: &[Option<usize>]) -> Vec<String> {
    (f.joints.iter().zip(link_of))
        .map(|(j, l)| l.map_or_else(|| j.name.clone(), |li| f.links[li].name.clone()))
        .collect()
}

/// Validates `frames:`: the carrying link exists (E0063, with "did you mean"), the name is new
/// among link frames and named frames (E0020), the origin is `{xyz, rpy}` as a joint's.
pub(super) fn lower_frames(
    cx: &mut Ctx<'_>,
    f: &ast::ModelFile,
    link_of: &[Option<usize>],
) -> Vec<NamedFrame> {
    let taken = link_frame_names(f, link_of);
    let mut out: Vec<NamedFrame> = Vec::new();
    for (i, fr) in f.frames.iter().enumerate() {
        let path = format!("frames[{i}]");
        let mut ok = true;
        let clash = if fr.name == "base" {
            Some("`base` is reserved for the fixed ground link".to_string())
        } else if taken.contains(&fr.name) {
            Some(format!("frame `{}` is already a link frame", fr.name))
        } else if out.iter().any(|o| o.name == fr.name) {
            Some(format!("frame `{}` is defined twice", fr.name))
        } else {
            None
        };
        if let Some(msg) = clash {
            cx.report(
                Diagnostic::error("E0020", msg)
                    .at(format!("{path}.name"))
                    .label("duplicate name")
                    .help("frame names share one list with the link frames (`FRAMES`): rename the frame"),
            );
            ok = false;
        }
        let joint = if fr.link == "base" || super::floating::is_root_link_name(f, &fr.link) {
            Some(None)
        } else {
            f.links
                .iter()
                .position(|l| l.name == fr.link)
                .and_then(|li| link_of.iter().position(|x| *x == Some(li)))
                .map(Some)
        };
        if joint.is_none() {
            // A link on an unknown joint was already reported as E0021.
            if !f.links.iter().any(|l| l.name == fr.link) {
                let mut d = Diagnostic::error(
                    "E0063",
                    format!(
                        "frame `{}` is on link `{}`, which does not exist",
                        fr.name, fr.link
                    ),
                )
                .at(format!("{path}.link"))
                .label("unknown link");
                let links = f.links.iter().map(|l| l.name.as_str()).chain(["base"]);
                if let Some(c) = did_you_mean(&fr.link, links) {
                    d = d.help(format!("did you mean `{c}`?"));
                }
                cx.report(d);
            }
            ok = false;
        }
        let origin = fr.origin.as_ref();
        let xyz = cx.opt_vec3(
            origin.and_then(|o| o.xyz.as_ref()),
            &format!("{path}.origin.xyz"),
        );
        let rpy = cx.opt_vec3(
            origin.and_then(|o| o.rpy.as_ref()),
            &format!("{path}.origin.rpy"),
        );
        let (Some(joint), Some(xyz), Some([roll, pitch, yaw]), true) = (joint, xyz, rpy, ok) else {
            continue;
        };
        // As a URDF origin: T = Trans(xyz) · Rz(yaw) · Ry(pitch) · Rx(roll).
        out.push(NamedFrame {
            name: fr.name.clone(),
            joint,
            origin: vec![
                Elem::Trans(xyz),
                Elem::RotZ(yaw),
                Elem::RotY(pitch),
                Elem::RotX(roll),
            ],
        });
    }
    out
}
