//! The map that makes a user's skinned glTF dog label like the parametric one: which of its
//! nodes are dynadog's joints, which of its vertices are the surface landmarks the keypoint
//! conventions use, and which of its joints (or materials) make which part.
//!
//! ```toml
//! scale = 0.01                      # metres per glTF unit (default 1)
//! animations = ["Walk", "Run"]      # poses are drawn from these (default: every animation)
//!
//! [joints]                          # dynadog joint (one of the 43) = glTF node name
//! root = "b_Hip_01"
//! head = "b_Head_05"
//!
//! [landmarks]                       # dynadog landmark = vertex of the dog's first skinned
//! nose = 29                         # primitive, or of the first primitive of a named node
//! left_ear_tip = { node = "fox", vertex = 23 }
//!
//! [parts]
//! by = "joint"                      # or "material"
//! default = "torso"                 # part of what nothing below names
//! [parts.map]                       # part = glTF joint nodes (each with the nodes below it
//! head = ["b_Head_05"]              # that are not named themselves) or material names
//! tail = ["b_Tail01_012"]
//! ```
//!
//! Names are checked against the model's tables (`dynadog model info` lists them) and against
//! the glTF file when the dog is loaded.

use crate::error::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::Path;

/// A landmark's vertex.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(untagged)]
pub enum VertexRef {
    /// A vertex of the first skinned primitive (else the first primitive).
    Index(u32),
    /// A vertex of the first primitive of the named node's mesh.
    OnNode {
        /// Node name.
        node: String,
        /// Vertex index in that primitive.
        vertex: u32,
    },
}

/// How triangles get their part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum PartsBy {
    /// The joint with the largest weight over the triangle's corners.
    #[default]
    Joint,
    /// The triangle's material.
    Material,
}

/// The `[parts]` table.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PartsMap {
    /// What names the parts.
    pub by: PartsBy,
    /// The part of triangles nothing names.
    pub default: String,
    /// Part name -> joint node names or material names.
    pub map: BTreeMap<String, Vec<String>>,
}

impl Default for PartsMap {
    fn default() -> Self {
        Self { by: PartsBy::Joint, default: "torso".into(), map: BTreeMap::new() }
    }
}

/// The whole map.
#[derive(Clone, Debug, PartialEq, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointMap {
    /// Metres per glTF unit.
    pub scale: f32,
    /// Animations to draw poses from (empty: all).
    pub animations: Vec<String>,
    /// dynadog joint name -> glTF node name.
    pub joints: BTreeMap<String, String>,
    /// dynadog landmark name -> vertex.
    pub landmarks: BTreeMap<String, VertexRef>,
    /// Parts.
    pub parts: PartsMap,
}

impl Default for JointMap {
    fn default() -> Self {
        Self {
            scale: 1.0,
            animations: Vec::new(),
            joints: BTreeMap::new(),
            landmarks: BTreeMap::new(),
            parts: PartsMap::default(),
        }
    }
}

impl JointMap {
    /// Reads and checks a map file (TOML); errors name the file, and the line where TOML
    /// gives one.
    pub fn read(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::file(path, format!("cannot read: {e}")))?;
        let map: Self = toml::from_str(&text).map_err(|e| {
            let line = e.span().map(|s| text[..s.start.min(text.len())].matches('\n').count() as u32 + 1);
            match line {
                Some(l) => Error::line(path, l, e.message().to_string()),
                None => Error::file(path, e.message().to_string()),
            }
        })?;
        map.check().map_err(|(key, m)| match super::toml_lines::key_line(&text, &key) {
            Some(l) => Error::line(path, l, m),
            None => Error::file(path, m),
        })?;
        Ok(map)
    }

    /// Names against the model's tables; an error comes with the key it is about (table
    /// names, then the key), for its line.
    fn check(&self) -> std::result::Result<(), (Vec<String>, String)> {
        use crate::model::landmarks::LANDMARK_NAMES;
        use crate::model::parts::{PART_NAMES, Part};
        use crate::pose::joints::joint_index;
        let at = |keys: &[&str], m: String| Err((keys.iter().map(|k| k.to_string()).collect(), m));
        if !(self.scale.is_finite() && self.scale > 0.0) {
            return at(&["scale"], format!("scale must be a positive number of metres per unit, got {}", self.scale));
        }
        for j in self.joints.keys() {
            if joint_index(j).is_none() {
                let m = format!("[joints] \"{j}\" is not one of dynadog's 43 joints (see `dynadog model info`)");
                return at(&["joints", j], m);
            }
        }
        for l in self.landmarks.keys() {
            if !LANDMARK_NAMES.contains(&l.as_str()) {
                let m = format!("[landmarks] \"{l}\" is not a landmark (known: {})", LANDMARK_NAMES.join(", "));
                return at(&["landmarks", l], m);
            }
        }
        if Part::from_name(&self.parts.default).is_none() {
            let m = format!("[parts] \"{}\" is not a part (known: {})", self.parts.default, PART_NAMES.join(", "));
            return at(&["parts", "default"], m);
        }
        for p in self.parts.map.keys() {
            if Part::from_name(p).is_none() {
                return at(
                    &["parts", "map", p],
                    format!("[parts] \"{p}\" is not a part (known: {})", PART_NAMES.join(", ")),
                );
            }
        }
        let mut seen = std::collections::BTreeSet::new();
        for (part, names) in &self.parts.map {
            for n in names {
                if !seen.insert(n) {
                    return at(&["parts", "map", part], format!("[parts.map] \"{n}\" is given to two parts"));
                }
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> std::result::Result<JointMap, String> {
        let m: JointMap = toml::from_str(text).map_err(|e| e.to_string())?;
        m.check().map_err(|(_, m)| m)?;
        Ok(m)
    }

    #[test]
    fn reads_every_section() {
        let m = parse(
            r#"
            scale = 0.01
            animations = ["Walk"]
            [joints]
            root = "b_Hip_01"
            [landmarks]
            nose = 12
            left_eye = { node = "fox", vertex = 3 }
            [parts]
            by = "material"
            default = "head"
            [parts.map]
            tail = ["fur_tail"]
            "#,
        )
        .unwrap();
        assert_eq!(m.scale, 0.01);
        assert_eq!(m.landmarks["nose"], VertexRef::Index(12));
        assert_eq!(m.landmarks["left_eye"], VertexRef::OnNode { node: "fox".into(), vertex: 3 });
        assert_eq!(m.parts.by, PartsBy::Material);
        assert_eq!(parse("").unwrap(), JointMap::default());
    }

    #[test]
    fn refusals_name_the_line_of_their_key() {
        let p = std::env::temp_dir().join(format!("dynadog-joint-map-{}.toml", std::process::id()));
        for (text, line) in [
            ("scale = 0.01\n\n[joints]\nroot = \"a\"\ntial = \"b\"\n", 5),
            ("[parts.map]\nhead = [\"a\"]\n\ntail = [\"a\"]\n", 4),
            ("# metres\nscale = -1\n", 2),
        ] {
            std::fs::write(&p, text).unwrap();
            let e = JointMap::read(&p).unwrap_err();
            assert_eq!(e.line, Some(line), "{e}");
        }
        std::fs::remove_file(&p).ok();
    }

    #[test]
    fn unknown_names_are_refused() {
        assert!(parse("[joints]\ntial = \"x\"").unwrap_err().contains("\"tial\" is not one of dynadog's 43 joints"));
        assert!(parse("[landmarks]\nsnout = 3").unwrap_err().contains("\"snout\" is not a landmark"));
        assert!(parse("[parts.map]\nwing = [\"a\"]").unwrap_err().contains("\"wing\" is not a part"));
        assert!(parse("scale = -1").unwrap_err().contains("scale"));
        assert!(parse("[parts.map]\nhead = [\"a\"]\ntail = [\"a\"]").unwrap_err().contains("two parts"));
        assert!(parse("colour = 3").is_err());
    }
}
