//! Wavefront OBJ: `v` positions and `f` faces (`i`, `i/t`, `i/t/n`, `i//n`; negative
//! indices count back from the last vertex read), every object and group merged, each
//! polygon split into a fan of triangles. Everything else (`vt`, `vn`, `o`, `g`, `s`,
//! `l`, `p`, `usemtl`, `mtllib` — material files are never read) is skipped.

use super::{Builder, MeshError, MeshPlace};
use nalgebra::Point3;

const FORMAT: &str = "OBJ";

pub(super) fn read(bytes: &[u8]) -> Result<Builder, MeshError> {
    let mut b = Builder::default();
    // 1-based indices past the vertices read so far (OBJ allows forward references),
    // checked once every vertex is read: (triangle, line)
    let mut forward: Vec<(usize, usize)> = Vec::new();
    let mut corners: Vec<u32> = Vec::new();
    for (k, raw) in bytes.split(|&c| c == b'\n').enumerate() {
        let at = MeshPlace::Line(k + 1);
        let bad = |problem: String| MeshError::Malformed {
            format: FORMAT,
            at,
            problem,
        };
        // names and comments may be in any encoding; numbers are ASCII
        let line = String::from_utf8_lossy(raw);
        let line = line.split('#').next().unwrap_or("");
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            Some("v") => {
                let mut c = [0.0; 3];
                for x in &mut c {
                    let w = words
                        .next()
                        .ok_or_else(|| bad("'v' needs three numbers".into()))?;
                    *x = w
                        .parse::<f64>()
                        .map_err(|_| bad(format!("'{w}' is not a number")))?;
                }
                b.vertex(Point3::new(c[0], c[1], c[2]), at)?;
            }
            Some("f") => {
                corners.clear();
                let mut ahead = false;
                for w in words {
                    let first = w.split('/').next().unwrap_or("");
                    let i: i64 = first
                        .parse()
                        .map_err(|_| bad(format!("'{w}' is not a vertex index")))?;
                    let have = b.vertices.len() as i64;
                    let index = if i < 0 {
                        have + i // -1 is the last vertex read
                    } else {
                        i - 1
                    };
                    if i == 0 || index < 0 {
                        return Err(bad(format!(
                            "vertex index {i} with {have} vertices read; expected 1 to {have} or -{have} to -1"
                        )));
                    }
                    if index >= have {
                        if index >= super::MAX_MESH_POSITIONS as i64 {
                            return Err(bad(format!(
                                "vertex index {i} is past the most positions a mesh may hold ({})",
                                super::MAX_MESH_POSITIONS
                            )));
                        }
                        ahead = true;
                    }
                    corners.push(index as u32);
                    if corners.len() >= 3 {
                        b.triangle_room(corners.len() as u64 - 2, at)?;
                    }
                }
                if corners.len() < 3 {
                    return Err(bad(format!(
                        "a face of {} vertices; expected at least 3",
                        corners.len()
                    )));
                }
                for j in 1..corners.len() - 1 {
                    if ahead {
                        forward.push((b.triangles.len(), k + 1));
                    }
                    b.triangles.push([corners[0], corners[j], corners[j + 1]]);
                }
            }
            _ => {}
        }
    }
    let n = b.vertices.len();
    if let Some(&(t, line)) = forward
        .iter()
        .find(|(t, _)| b.triangles[*t].iter().any(|&i| i as usize >= n))
    {
        let i = b.triangles[t]
            .iter()
            .find(|&&i| i as usize >= n)
            .unwrap_or(&0);
        return Err(MeshError::Malformed {
            format: FORMAT,
            at: MeshPlace::Line(line),
            problem: format!(
                "vertex index {} but the file has {n} vertices",
                *i as u64 + 1
            ),
        });
    }
    Ok(b)
}
