//! LAMMPS data files of this model (`atom_style molecular`).
//!
//! Convention (as in data/lammps-cases): `Atoms # molecular` lines are
//! `id mol type x y z`; type 1 = sheet vertex, type 2 = ring vertex; atom id 1
//! is the tip. `Bonds`: every lattice edge. `Dihedrals`: quads `i j k l`,
//! `j-k` the shared edge, `i` and `l` the opposite vertices. An optional
//! `Bond Coeffs` section (`type K r0`) gives per-type rest lengths (dcone
//! writes one for cones); without it every bond rests at the scene's spacing.
use crate::error::{Error, Result};
use crate::mesh::{Mesh, Topology};
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

#[derive(Clone, Debug, Default)]
pub struct LammpsData {
    pub path: PathBuf,
    /// `(id, mol, type, [x, y, z])`
    pub atoms: Vec<(usize, usize, usize, [f64; 3])>,
    /// `(type, a, b)` atom ids
    pub bonds: Vec<(usize, usize, usize)>,
    /// `(type, i, j, k, l)` atom ids
    pub dihedrals: Vec<(usize, [usize; 4])>,
    /// bond type -> (K, r0)
    pub bond_coeffs: HashMap<usize, (f64, f64)>,
}

fn parse_err(path: &Path, line: usize, message: impl Into<String>) -> Error {
    Error::LammpsData { path: path.to_path_buf(), line, message: message.into() }
}

impl LammpsData {
    pub fn read(path: &Path) -> Result<LammpsData> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<LammpsData> {
        let mut data = LammpsData { path: path.to_path_buf(), ..Default::default() };
        let mut section = String::new();
        let mut counts: HashMap<&str, usize> = HashMap::new();
        for (ln, raw) in text.lines().enumerate().skip(1) {
            let line_no = ln + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            if line.chars().next().is_some_and(|c| c.is_ascii_alphabetic()) {
                section = line.to_string();
                continue;
            }
            let tok: Vec<&str> = line.split_whitespace().collect();
            let num = |k: usize| -> Result<f64> {
                tok.get(k)
                    .ok_or_else(|| parse_err(path, line_no, format!("expected at least {} fields in `{line}`", k + 1)))?
                    .parse::<f64>()
                    .map_err(|_| parse_err(path, line_no, format!("field {} of `{line}` is not a number", k + 1)))
            };
            let int = |k: usize| -> Result<usize> {
                tok.get(k)
                    .ok_or_else(|| parse_err(path, line_no, format!("expected at least {} fields in `{line}`", k + 1)))?
                    .parse::<usize>()
                    .map_err(|_| parse_err(path, line_no, format!("field {} of `{line}` is not an integer", k + 1)))
            };
            match section.as_str() {
                "" => {
                    // header: "N atoms", "xlo xhi", ...
                    for key in ["atoms", "bonds", "dihedrals"] {
                        if tok.len() == 2 && tok[1] == key {
                            counts.insert(key, int(0)?);
                        }
                    }
                }
                "Atoms" => {
                    if tok.len() < 6 {
                        return Err(parse_err(path, line_no, "an atom line needs `id mol type x y z` (atom_style molecular)"));
                    }
                    data.atoms.push((int(0)?, int(1)?, int(2)?, [num(3)?, num(4)?, num(5)?]));
                }
                "Bonds" => data.bonds.push((int(1)?, int(2)?, int(3)?)),
                "Dihedrals" => data.dihedrals.push((int(1)?, [int(2)?, int(3)?, int(4)?, int(5)?])),
                "Bond Coeffs" => {
                    data.bond_coeffs.insert(int(0)?, (num(1)?, num(2)?));
                }
                _ => {} // Masses, Velocities, coefficient sections we do not need
            }
        }
        for (key, have) in [("atoms", data.atoms.len()), ("bonds", data.bonds.len()), ("dihedrals", data.dihedrals.len())] {
            if let Some(&want) = counts.get(key) {
                if want != have {
                    return Err(parse_err(path, 0, format!("header says {want} {key}, the file lists {have}")));
                }
            }
        }
        if data.atoms.is_empty() {
            return Err(parse_err(path, 0, "no Atoms section"));
        }
        let mut seen: HashMap<usize, usize> = HashMap::new();
        for (k, a) in data.atoms.iter().enumerate() {
            if let Some(first) = seen.insert(a.0, k) {
                return Err(parse_err(path, 0, format!("atom id {} is listed twice in Atoms (entries {} and {})", a.0, first + 1, k + 1)));
            }
        }
        Ok(data)
    }

    /// The sheet (type 1 atoms in id order, tip = id 1) and the ring (type 2).
    pub fn to_mesh(&self, default_rest: f64) -> Result<(Mesh, Vec<[f64; 3]>)> {
        let p = &self.path;
        let mut sheet: Vec<&(usize, usize, usize, [f64; 3])> = self.atoms.iter().filter(|a| a.2 == 1).collect();
        sheet.sort_by_key(|a| a.0);
        let ring: Vec<[f64; 3]> = self.atoms.iter().filter(|a| a.2 == 2).map(|a| a.3).collect();
        if let Some(a) = self.atoms.iter().find(|a| a.2 != 1 && a.2 != 2) {
            return Err(parse_err(p, 0, format!("atom {} has type {}; allowed: 1 (sheet) or 2 (ring)", a.0, a.2)));
        }
        if sheet.first().map(|a| a.0) != Some(1) {
            return Err(parse_err(p, 0, "atom id 1 (the tip) must be a sheet atom (type 1)"));
        }
        let index: HashMap<usize, usize> = sheet.iter().enumerate().map(|(k, a)| (a.0, k)).collect();
        let sheet_index = |id: usize, what: &str| -> Result<usize> {
            index.get(&id).copied().ok_or_else(|| parse_err(p, 0, format!("{what} uses atom {id}, which is not a sheet atom")))
        };
        let mut bonds = Vec::with_capacity(self.bonds.len());
        let mut rest = Vec::with_capacity(self.bonds.len());
        for &(t, a, b) in &self.bonds {
            let (i, j) = (sheet_index(a, "a bond")?, sheet_index(b, "a bond")?);
            bonds.push([i.min(j), i.max(j)]);
            rest.push(self.bond_coeffs.get(&t).map_or(default_rest, |c| c.1));
        }
        let mut edges: HashMap<[usize; 2], usize> = HashMap::new();
        for (k, b) in bonds.iter().enumerate() {
            if let Some(first) = edges.insert(*b, k) {
                let id = |v: usize| sheet[v].0;
                return Err(parse_err(p, 0, format!("atoms {} and {} are bonded twice (Bonds entries {} and {})", id(b[0]), id(b[1]), first + 1, k + 1)));
            }
        }
        let mut hinges = Vec::with_capacity(self.dihedrals.len());
        // one hinge per shared edge j-k: a second is a duplicated dihedral
        let mut central: HashMap<[usize; 2], usize> = HashMap::new();
        for (k, &(_, q)) in self.dihedrals.iter().enumerate() {
            let mut h = [0; 4];
            for s in 0..4 {
                h[s] = sheet_index(q[s], "a dihedral")?;
            }
            if let Some(first) = central.insert([h[1].min(h[2]), h[1].max(h[2])], k) {
                return Err(parse_err(
                    p,
                    0,
                    format!("two dihedrals share the edge {}-{} (Dihedrals entries {} and {}); each edge has at most one hinge", q[1], q[2], first + 1, k + 1),
                ));
            }
            hinges.push(h);
        }
        let n = sheet.len();
        // the triangles of the hinges (i j k and j k l around the shared edge j-k), for the intersection checks
        let mut triangles: Vec<[usize; 3]> = hinges.iter().flat_map(|h| [[h[0], h[1], h[2]], [h[1], h[2], h[3]]]).collect();
        let mut seen = std::collections::HashSet::new();
        triangles.retain(|t| {
            let mut k = *t;
            k.sort_unstable();
            seen.insert(k)
        });
        let topology = Topology { n_vertices: n, triangles, bonds, hinges };
        let positions = sheet.iter().flat_map(|a| a.3).collect();
        let ids = sheet.iter().map(|a| a.0).collect();
        Ok((Mesh { positions, topology, rest_lengths: rest, tip: 0, ids }, ring))
    }
}

/// Writes the data file of a sheet at `x` with its ring; returns the text.
/// Bond types are the distinct rest lengths (one type for a flat disk), listed
/// with `K = k / 2` in a `Bond Coeffs` section.
pub fn write_data(mesh: &Mesh, x: &[f64], ring: &[[f64; 3]], k: f64, title: &str) -> String {
    let n = mesh.n_vertices();
    let mut types: Vec<f64> = Vec::new();
    let mut bond_type = Vec::with_capacity(mesh.rest_lengths.len());
    let mut seen: HashMap<u64, usize> = HashMap::new();
    for &r0 in &mesh.rest_lengths {
        let t = *seen.entry(r0.to_bits()).or_insert_with(|| {
            types.push(r0);
            types.len()
        });
        bond_type.push(t);
    }
    let (lo, hi) = super::bounds(x, ring);
    let mut s = String::new();
    let _ = writeln!(s, "LAMMPS data file: {title}\n");
    let _ = writeln!(s, "{} atoms\n{} bonds\n{} dihedrals", n + ring.len(), mesh.topology.bonds.len(), mesh.topology.hinges.len());
    let _ = writeln!(s, "2 atom types\n{} bond types\n1 dihedral types\n", types.len().max(1));
    for (a, ax) in ["x", "y", "z"].iter().enumerate() {
        let _ = writeln!(s, "{:?} {:?} {ax}lo {ax}hi", lo[a] - 2.0, hi[a] + 2.0);
    }
    let _ = writeln!(s, "\nMasses\n\n1 1.0\n2 1.0\n");
    if !types.is_empty() {
        let _ = writeln!(s, "Bond Coeffs # harmonic\n");
        for (t, r0) in types.iter().enumerate() {
            let _ = writeln!(s, "{} {:?} {:?}", t + 1, 0.5 * k, r0);
        }
        let _ = writeln!(s);
    }
    let _ = writeln!(s, "Atoms # molecular\n");
    for v in 0..n {
        let _ = writeln!(s, "{} 1 1 {:?} {:?} {:?}", mesh.ids[v], x[3 * v], x[3 * v + 1], x[3 * v + 2]);
    }
    let max_id = mesh.ids.iter().copied().max().unwrap_or(0);
    for (r, p) in ring.iter().enumerate() {
        let _ = writeln!(s, "{} 2 2 {:?} {:?} {:?}", max_id + 1 + r, p[0], p[1], p[2]);
    }
    let _ = writeln!(s, "\nBonds\n");
    for (b, (e, t)) in mesh.topology.bonds.iter().zip(&bond_type).enumerate() {
        let _ = writeln!(s, "{} {} {} {}", b + 1, t, mesh.ids[e[0]], mesh.ids[e[1]]);
    }
    let _ = writeln!(s, "\nDihedrals\n");
    for (h, q) in mesh.topology.hinges.iter().enumerate() {
        let _ = writeln!(s, "{} 1 {} {} {} {}", h + 1, mesh.ids[q[0]], mesh.ids[q[1]], mesh.ids[q[2]], mesh.ids[q[3]]);
    }
    s
}
