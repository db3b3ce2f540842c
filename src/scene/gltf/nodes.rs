//! The node hierarchy: every node's world matrix, with an animation's translation, rotation
//! and scale in place of the node's own where it animates them.

use super::animation::AnimatedPose;
use super::document::Document;
use crate::error::Result;
use glam::{Mat4, Quat, Vec3};

/// The scene's nodes at one pose: world matrices, parents and the nodes drawn.
pub struct PosedNodes {
    /// World matrix of every node.
    pub world: Vec<Mat4>,
    /// Parent of every node.
    pub parent: Vec<Option<usize>>,
    /// Nodes of the scene, in index order.
    pub drawn: Vec<usize>,
}

/// A node's local transform: its matrix, or T * R * S with animated parts substituted.
pub fn local_matrix(node: &gltf::Node, pose: &AnimatedPose) -> Mat4 {
    let i = node.index();
    let animated = pose.translation.contains_key(&i) || pose.rotation.contains_key(&i) || pose.scale.contains_key(&i);
    match node.transform() {
        gltf::scene::Transform::Matrix { matrix } if !animated => Mat4::from_cols_array_2d(&matrix),
        t => {
            let (t0, r0, s0) = t.decomposed();
            let t = pose.translation.get(&i).copied().unwrap_or(t0);
            let r = pose.rotation.get(&i).copied().unwrap_or(r0);
            let s = pose.scale.get(&i).copied().unwrap_or(s0);
            Mat4::from_scale_rotation_translation(
                Vec3::from_array(s),
                Quat::from_array(r).normalize(),
                Vec3::from_array(t),
            )
        }
    }
}

/// World matrices of every node (indexed like the document's nodes), and each node's parent.
/// A node that is its own ancestor is an error (the format requires a forest).
pub fn world_matrices(doc: &Document, pose: &AnimatedPose) -> Result<(Vec<Mat4>, Vec<Option<usize>>)> {
    let n = doc.doc.nodes().len();
    let mut parent = vec![None; n];
    for node in doc.doc.nodes() {
        for child in node.children() {
            if parent[child.index()].is_some() {
                return Err(doc.error(format!("node {} has two parents", child.index())));
            }
            parent[child.index()] = Some(node.index());
        }
    }
    let locals: Vec<Mat4> = doc.doc.nodes().map(|node| local_matrix(&node, pose)).collect();
    if let Some(bad) = locals.iter().position(|m| !m.is_finite()) {
        return Err(doc.error(format!("node {bad}: its transform is not finite")));
    }
    let mut world: Vec<Option<Mat4>> = vec![None; n];
    for start in 0..n {
        // Walk up to the first node whose world matrix is known, then back down.
        let mut chain = vec![start];
        while let Some(p) = parent[*chain.last().unwrap()] {
            if world[p].is_some() {
                break;
            }
            if chain.len() > n {
                return Err(doc.error(format!("node {start}: the node hierarchy has a cycle")));
            }
            chain.push(p);
        }
        for &i in chain.iter().rev() {
            if world[i].is_none() {
                let up = parent[i].and_then(|p| world[p]).unwrap_or(Mat4::IDENTITY);
                world[i] = Some(up * locals[i]);
            }
        }
    }
    Ok((world.into_iter().map(|m| m.unwrap_or(Mat4::IDENTITY)).collect(), parent))
}

/// The nodes to draw: those of the default scene (or of the first scene), with every
/// descendant; without scenes, every node.
pub fn drawn_nodes(doc: &Document, parent: &[Option<usize>]) -> Vec<usize> {
    let scene = doc.doc.default_scene().or_else(|| doc.doc.scenes().next());
    let Some(scene) = scene else {
        return (0..parent.len()).collect();
    };
    let mut out = Vec::new();
    let mut stack: Vec<gltf::Node> = scene.nodes().collect();
    let mut seen = vec![false; parent.len()];
    while let Some(node) = stack.pop() {
        if std::mem::replace(&mut seen[node.index()], true) {
            continue;
        }
        out.push(node.index());
        stack.extend(node.children());
    }
    out.sort_unstable();
    out
}

/// True when `node` is `ancestor` or below it.
pub fn is_under(node: usize, ancestor: usize, parent: &[Option<usize>]) -> bool {
    let mut cur = Some(node);
    let mut steps = 0;
    while let Some(c) = cur {
        if c == ancestor {
            return true;
        }
        steps += 1;
        if steps > parent.len() {
            return false;
        }
        cur = parent[c];
    }
    false
}
