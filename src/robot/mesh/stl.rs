//! STL, binary and ASCII: three vertices per triangle, as the file stores them.
//!
//! A binary file is 80 header bytes, a little-endian u32 triangle count N, then N
//! records of 50 bytes (normal, three vertices, attribute), so its size is 84 + 50·N
//! exactly; that is how it is told from ASCII (whose files start with `solid`, as many
//! binary headers do too). N is checked against the file's size and the budget before
//! anything is allocated.

use super::{Builder, MeshError, MeshPlace};
use nalgebra::Point3;

const FORMAT: &str = "STL";
const HEADER: usize = 84;
const RECORD: usize = 50;

pub(super) fn read(bytes: &[u8]) -> Result<Builder, MeshError> {
    let claimed = bytes
        .get(80..84)
        .map(|c| u32::from_le_bytes([c[0], c[1], c[2], c[3]]) as u64);
    let size = bytes.len() as u64;
    if let Some(n) = claimed
        && HEADER as u64 + RECORD as u64 * n == size
    {
        return binary(bytes, n);
    }
    let text_start = bytes.iter().position(|c| !c.is_ascii_whitespace());
    // many binary headers start with "solid" too: ASCII only if it is text
    if text_start.is_some_and(|s| bytes[s..].starts_with(b"solid"))
        && (claimed.is_none() || std::str::from_utf8(bytes).is_ok())
    {
        return ascii(bytes);
    }
    Err(MeshError::Malformed {
        format: FORMAT,
        at: MeshPlace::File,
        problem: match claimed {
            Some(n) => format!(
                "binary: its header claims {n} triangles, which take 84 + 50·{n} = {} bytes, but the file has {size}; and not ASCII STL (text that starts with 'solid')",
                HEADER as u64 + RECORD as u64 * n
            ),
            None => format!(
                "{size} bytes: shorter than a binary STL header (84 bytes), and not ASCII STL (which starts with 'solid')"
            ),
        },
    })
}

fn binary(bytes: &[u8], n: u64) -> Result<Builder, MeshError> {
    let mut b = Builder::default();
    b.triangle_room(n, MeshPlace::Byte(80))?;
    b.vertex_room(3 * n, MeshPlace::Byte(80))?;
    b.vertices.reserve_exact(3 * n as usize);
    b.triangles.reserve_exact(n as usize);
    let f = |at: usize| {
        f64::from(f32::from_le_bytes([
            bytes[at],
            bytes[at + 1],
            bytes[at + 2],
            bytes[at + 3],
        ]))
    };
    for k in 0..n as usize {
        let record = HEADER + RECORD * k;
        let first = b.vertices.len() as u32;
        for v in 0..3 {
            let at = record + 12 + 12 * v; // after the normal
            b.vertices.push(Point3::new(f(at), f(at + 4), f(at + 8)));
        }
        b.triangles.push([first, first + 1, first + 2]);
    }
    Ok(b)
}

fn ascii(bytes: &[u8]) -> Result<Builder, MeshError> {
    let text = std::str::from_utf8(bytes).map_err(|e| MeshError::Malformed {
        format: FORMAT,
        at: MeshPlace::Line(
            1 + bytes[..e.valid_up_to()]
                .iter()
                .filter(|&&c| c == b'\n')
                .count(),
        ),
        problem: "ASCII STL that is not UTF-8 text".into(),
    })?;
    let mut b = Builder::default();
    let mut corners = 0usize; // vertices of the current facet
    let mut facet_line = 0;
    for (k, line) in text.lines().enumerate() {
        let at = MeshPlace::Line(k + 1);
        let bad = |problem: String| MeshError::Malformed {
            format: FORMAT,
            at,
            problem,
        };
        let mut words = line.split_ascii_whitespace();
        match words.next() {
            Some("vertex") => {
                let mut c = [0.0; 3];
                for x in &mut c {
                    let w = words
                        .next()
                        .ok_or_else(|| bad("'vertex' needs three numbers".into()))?;
                    *x = w
                        .parse::<f64>()
                        .map_err(|_| bad(format!("'{w}' is not a number")))?;
                }
                if corners == 3 {
                    return Err(bad(format!(
                        "a fourth vertex in the facet of line {facet_line}; expected triangles"
                    )));
                }
                b.vertex(Point3::new(c[0], c[1], c[2]), at)?;
                corners += 1;
            }
            Some("facet") => {
                corners = 0;
                facet_line = k + 1;
            }
            Some("endfacet") | Some("endloop") if corners != 3 && corners != 0 => {
                return Err(bad(format!(
                    "the facet of line {facet_line} has {corners} vertices; expected 3"
                )));
            }
            Some("endfacet") => {
                if corners == 3 {
                    let first = b.vertices.len() as u32 - 3;
                    b.triangle([first, first + 1, first + 2], at)?;
                }
                corners = 0;
            }
            _ => {} // solid, outer loop, endloop, endsolid, blank lines
        }
    }
    if corners != 0 {
        return Err(MeshError::Malformed {
            format: FORMAT,
            at: MeshPlace::Line(facet_line),
            problem: "the file ends inside this facet".into(),
        });
    }
    Ok(b)
}
