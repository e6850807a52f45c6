//! The URDF as a tree of link and joint indices, checked (unique names, known links, one
//! parent per link), with the root, ancestor and path queries the import needs.

use std::collections::{BTreeMap, BTreeSet};

use urdf_rs::Robot;

use super::ImportError;

pub(super) struct Tree<'a> {
    pub(super) robot: &'a Robot,
    /// Joint that has the link as its child.
    pub(super) parent_joint: Vec<Option<usize>>,
    /// Joints that have the link as their parent, in declaration order.
    pub(super) child_joints: Vec<Vec<usize>>,
    /// Parent and child link of every joint.
    pub(super) joint_links: Vec<(usize, usize)>,
    pub(super) link_index: BTreeMap<&'a str, usize>,
}

impl<'a> Tree<'a> {
    pub(super) fn new(robot: &'a Robot) -> Result<Tree<'a>, ImportError> {
        if robot.links.is_empty() {
            return Err(ImportError::NoLinks);
        }
        let mut link_index = BTreeMap::new();
        for (i, l) in robot.links.iter().enumerate() {
            if link_index.insert(l.name.as_str(), i).is_some() {
                return Err(ImportError::DuplicateLink(l.name.clone()));
            }
        }
        let mut joint_names = BTreeSet::new();
        let mut parent_joint: Vec<Option<usize>> = vec![None; robot.links.len()];
        let mut child_joints = vec![Vec::new(); robot.links.len()];
        let mut joint_links = Vec::new();
        for (ji, j) in robot.joints.iter().enumerate() {
            if !joint_names.insert(j.name.as_str()) {
                return Err(ImportError::DuplicateJoint(j.name.clone()));
            }
            let find = |link: &str| {
                link_index
                    .get(link)
                    .copied()
                    .ok_or_else(|| ImportError::UnknownLink {
                        joint: j.name.clone(),
                        link: link.to_string(),
                    })
            };
            let (p, c) = (find(&j.parent.link)?, find(&j.child.link)?);
            if let Some(first) = parent_joint[c] {
                return Err(ImportError::MultipleParents {
                    link: j.child.link.clone(),
                    first: robot.joints[first].name.clone(),
                    second: j.name.clone(),
                });
            }
            parent_joint[c] = Some(ji);
            child_joints[p].push(ji);
            joint_links.push((p, c));
        }
        Ok(Tree {
            robot,
            parent_joint,
            child_joints,
            joint_links,
            link_index,
        })
    }

    pub(super) fn link_name(&self, l: usize) -> &'a str {
        &self.robot.links[l].name
    }

    pub(super) fn find_link(&self, role: &'static str, name: &str) -> Result<usize, ImportError> {
        self.link_index
            .get(name)
            .copied()
            .ok_or_else(|| ImportError::NoSuchLink {
                role,
                link: name.to_string(),
            })
    }

    /// The topmost ancestor of `l`.
    pub(super) fn top_of(&self, mut l: usize) -> Result<usize, ImportError> {
        for _ in 0..=self.robot.links.len() {
            match self.parent_joint[l] {
                None => return Ok(l),
                Some(j) => l = self.joint_links[j].0,
            }
        }
        Err(ImportError::Cycle(self.link_name(l).to_string()))
    }

    /// The unique root link.
    pub(super) fn root(&self) -> Result<usize, ImportError> {
        let roots: Vec<usize> = (0..self.robot.links.len())
            .filter(|&l| self.parent_joint[l].is_none())
            .collect();
        match roots.as_slice() {
            [] => Err(ImportError::Cycle(self.link_name(0).to_string())),
            [r] => Ok(*r),
            _ => Err(ImportError::MultipleRoots(
                roots
                    .iter()
                    .map(|&l| self.link_name(l).to_string())
                    .collect(),
            )),
        }
    }

    /// Joints on the path from `base` down to `tip`.
    pub(super) fn path(&self, base: usize, tip: usize) -> Result<BTreeSet<usize>, ImportError> {
        let mut joints = BTreeSet::new();
        let mut l = tip;
        while l != base {
            match self.parent_joint[l] {
                Some(j) if joints.insert(j) => l = self.joint_links[j].0,
                Some(_) => return Err(ImportError::Cycle(self.link_name(l).to_string())),
                None => {
                    return Err(ImportError::NoPath {
                        base: self.link_name(base).to_string(),
                        tip: self.link_name(tip).to_string(),
                    })
                }
            }
        }
        Ok(joints)
    }
}
