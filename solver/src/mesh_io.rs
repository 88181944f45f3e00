//! Reading and writing plain triangle meshes (OBJ, STL, PLY).
//!
//! Plain data in, plain data out: vertices in the file's units, triangles as
//! zero-based vertex indices. Polygons in OBJ files are fan-triangulated.

use nalgebra::Vector3;
use std::fmt::Write as _;

/// A plain triangle mesh.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TriangleMesh {
    /// Vertex positions, in the file's units.
    pub vertices: Vec<Vector3<f64>>,
    /// Triangles as zero-based vertex indices.
    pub triangles: Vec<[usize; 3]>,
}

/// Why a mesh file could not be read.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshReadError {
    /// A line of a text file could not be read.
    #[error("line {line}: {message}")]
    Line {
        /// One-based line number.
        line: usize,
        /// What is wrong with the line.
        message: String,
    },
    /// The file as a whole is malformed; the message says how.
    #[error("{0}")]
    Format(String),
}

fn line_error(line: usize, message: impl Into<String>) -> MeshReadError {
    MeshReadError::Line { line, message: message.into() }
}

fn parse_finite(token: Option<&str>, line: usize, what: &str) -> Result<f64, MeshReadError> {
    let token = token.ok_or_else(|| line_error(line, format!("missing {what}")))?;
    let value: f64 = token.parse().map_err(|_| line_error(line, format!("{what} '{token}' is not a number")))?;
    if value.is_finite() {
        Ok(value)
    } else {
        Err(line_error(line, format!("{what} '{token}' is not finite")))
    }
}

/// Parses Wavefront OBJ text: `v x y z` and `f a b c …` records (1-based or
/// negative relative indices, `a/b/c` forms allowed); everything else is ignored.
pub fn parse_obj(text: &str) -> Result<TriangleMesh, MeshReadError> {
    let mut mesh = TriangleMesh::default();
    for (number, raw) in text.lines().enumerate() {
        let line = number + 1;
        let mut tokens = raw.split_whitespace();
        match tokens.next() {
            Some("v") => {
                let x = parse_finite(tokens.next(), line, "x")?;
                let y = parse_finite(tokens.next(), line, "y")?;
                let z = parse_finite(tokens.next(), line, "z")?;
                mesh.vertices.push(Vector3::new(x, y, z));
            }
            Some("f") => {
                let mut corners = Vec::with_capacity(4);
                for token in tokens {
                    let index_text = token.split('/').next().unwrap_or("");
                    let index: i64 = index_text
                        .parse()
                        .map_err(|_| line_error(line, format!("face index '{token}' is not an integer")))?;
                    let count = mesh.vertices.len() as i64;
                    let resolved = if index > 0 { index - 1 } else { count + index };
                    if index == 0 || resolved < 0 || resolved >= count {
                        return Err(line_error(line, format!("face index {index} refers to no vertex")));
                    }
                    corners.push(resolved as usize);
                }
                if corners.len() < 3 {
                    return Err(line_error(line, "a face needs at least three vertices"));
                }
                for k in 1..corners.len() - 1 {
                    mesh.triangles.push([corners[0], corners[k], corners[k + 1]]);
                }
            }
            _ => {}
        }
    }
    if mesh.triangles.is_empty() {
        return Err(MeshReadError::Format("the OBJ file has no faces".into()));
    }
    Ok(mesh)
}

/// Parses an STL file, binary or ASCII. Coincident corners are merged exactly
/// (bitwise-equal coordinates), since STL stores every triangle on its own.
pub fn parse_stl(bytes: &[u8]) -> Result<TriangleMesh, MeshReadError> {
    let is_binary = bytes.len() >= 84 && {
        let count = u32::from_le_bytes([bytes[80], bytes[81], bytes[82], bytes[83]]) as usize;
        bytes.len() == 84 + 50 * count
    };
    let corners = if is_binary { stl_binary_corners(bytes)? } else { stl_ascii_corners(bytes)? };
    let mut mesh = TriangleMesh::default();
    let mut index_of = std::collections::HashMap::new();
    for triangle in corners.chunks_exact(3) {
        let mut indices = [0usize; 3];
        for (slot, corner) in indices.iter_mut().zip(triangle) {
            if !corner.iter().all(|c| c.is_finite()) {
                return Err(MeshReadError::Format("the STL file has a non-finite coordinate".into()));
            }
            let key = corner.map(f64::to_bits);
            *slot = *index_of.entry(key).or_insert_with(|| {
                mesh.vertices.push(Vector3::from(*corner));
                mesh.vertices.len() - 1
            });
        }
        mesh.triangles.push(indices);
    }
    if mesh.triangles.is_empty() {
        return Err(MeshReadError::Format("the STL file has no facets".into()));
    }
    Ok(mesh)
}

fn stl_binary_corners(bytes: &[u8]) -> Result<Vec<[f64; 3]>, MeshReadError> {
    let mut corners = Vec::new();
    for facet in bytes[84..].chunks_exact(50) {
        // 12 bytes of normal, then three corners of three little-endian f32.
        for corner in 0..3 {
            let mut point = [0.0; 3];
            for (axis, value) in point.iter_mut().enumerate() {
                let at = 12 + corner * 12 + axis * 4;
                *value = f32::from_le_bytes([facet[at], facet[at + 1], facet[at + 2], facet[at + 3]]) as f64;
            }
            corners.push(point);
        }
    }
    Ok(corners)
}

fn stl_ascii_corners(bytes: &[u8]) -> Result<Vec<[f64; 3]>, MeshReadError> {
    let text = std::str::from_utf8(bytes)
        .map_err(|_| MeshReadError::Format("the STL file is neither binary nor ASCII text".into()))?;
    if !text.trim_start().starts_with("solid") {
        return Err(MeshReadError::Format("an ASCII STL file must start with 'solid'".into()));
    }
    let mut corners = Vec::new();
    for (number, raw) in text.lines().enumerate() {
        let mut tokens = raw.split_whitespace();
        if tokens.next() == Some("vertex") {
            let line = number + 1;
            corners.push([
                parse_finite(tokens.next(), line, "x")?,
                parse_finite(tokens.next(), line, "y")?,
                parse_finite(tokens.next(), line, "z")?,
            ]);
        }
    }
    if corners.len() % 3 != 0 {
        return Err(MeshReadError::Format("the STL file has a facet without three vertices".into()));
    }
    Ok(corners)
}

/// Writes OBJ text; `groups` optionally names consecutive triangle ranges
/// (`(name, first_triangle)`, ascending), e.g. one group per body.
pub fn write_obj(mesh: &TriangleMesh, groups: &[(String, usize)]) -> String {
    let mut out = String::new();
    for v in &mesh.vertices {
        let _ = writeln!(out, "v {} {} {}", v.x, v.y, v.z);
    }
    let mut next_group = groups.iter().peekable();
    for (index, t) in mesh.triangles.iter().enumerate() {
        while let Some((name, _)) = next_group.next_if(|(_, first)| *first == index) {
            let _ = writeln!(out, "g {name}");
        }
        let _ = writeln!(out, "f {} {} {}", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    out
}

/// Writes ASCII PLY text.
pub fn write_ply(mesh: &TriangleMesh) -> String {
    let mut out = String::new();
    let _ = write!(
        out,
        "ply\nformat ascii 1.0\nelement vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        mesh.vertices.len(),
        mesh.triangles.len()
    );
    for v in &mesh.vertices {
        let _ = writeln!(out, "{} {} {}", v.x, v.y, v.z);
    }
    for t in &mesh.triangles {
        let _ = writeln!(out, "3 {} {} {}", t[0], t[1], t[2]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> TriangleMesh {
        TriangleMesh {
            vertices: vec![
                Vector3::new(0.0, 0.0, 0.0),
                Vector3::new(1.0, 0.0, 0.0),
                Vector3::new(0.0, 1.0, 0.0),
                Vector3::new(0.0, 0.0, 1.0),
            ],
            triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
        }
    }

    #[test]
    fn obj_round_trip() {
        let mesh = tetrahedron();
        assert_eq!(parse_obj(&write_obj(&mesh, &[("body0".into(), 0)])).unwrap(), mesh);
    }

    #[test]
    fn obj_quads_are_split_and_relative_indices_resolved() {
        let text = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4/1 -3/2 -2/3 -1/4\n";
        let mesh = parse_obj(text).unwrap();
        assert_eq!(mesh.triangles, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn obj_errors_name_the_line() {
        assert_eq!(parse_obj("v 0 0 0\nv 1 0 nan\n").unwrap_err(), line_error(2, "z 'nan' is not finite"));
        assert_eq!(parse_obj("v 0 0 0\nf 1 2 3\n").unwrap_err(), line_error(2, "face index 2 refers to no vertex"));
    }

    #[test]
    fn stl_ascii_and_binary_agree() {
        let mesh = tetrahedron();
        let mut ascii = String::from("solid t\n");
        let mut binary = vec![0u8; 80];
        binary.extend_from_slice(&(mesh.triangles.len() as u32).to_le_bytes());
        for t in &mesh.triangles {
            ascii.push_str("facet normal 0 0 0\nouter loop\n");
            binary.extend_from_slice(&[0u8; 12]);
            for &i in t {
                let v = mesh.vertices[i];
                ascii.push_str(&format!("vertex {} {} {}\n", v.x, v.y, v.z));
                for c in [v.x, v.y, v.z] {
                    binary.extend_from_slice(&(c as f32).to_le_bytes());
                }
            }
            ascii.push_str("endloop\nendfacet\n");
            binary.extend_from_slice(&[0u8; 2]);
        }
        ascii.push_str("endsolid t\n");
        // STL has no shared vertices: they are numbered in order of first appearance.
        let expected = TriangleMesh {
            vertices: [0, 2, 1, 3].iter().map(|&i| mesh.vertices[i]).collect(),
            triangles: vec![[0, 1, 2], [0, 2, 3], [0, 3, 1], [2, 1, 3]],
        };
        assert_eq!(parse_stl(ascii.as_bytes()).unwrap(), expected);
        assert_eq!(parse_stl(&binary).unwrap(), expected);
    }
}
