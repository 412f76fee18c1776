//! The scene tree a remote client sees, with CoppeliaSim-style paths and
//! handles (small integers, stable for a session):
//!
//! ```text
//! /<robot>                 the robot's base (its URDF name, e.g. /fanuc_m710ic50)
//! /<robot>/<joint>         every actuated joint, by its URDF name (joint_1 …)
//! /<robot>/<link>          every link
//! /<robot>/tcp             the tool centre point
//! /Bill                    the first co-worker (CoppeliaSim's walking human is "Bill")
//! /Bill/<part>             its body parts (head, torso, upper_arm_left, …)
//! /Bill[i], /Bill[i]/<part>   co-worker i + 1 of a cell of several (CoppeliaSim's
//!                          index syntax: the i-th object of that alias, from 0)
//! collections robot, coworker   (for checkDistance; coworker: every co-worker)
//! ```
//!
//! A joint and a link may share a name only in different branches of
//! CoppeliaSim's tree; here both hang under the robot, so a link whose name
//! is taken by a joint is reached as `/<robot>/link:<name>`.

use crate::human::BodyPart;
use crate::robot::{LinkId, RobotModel};

/// The first collection handle (CoppeliaSim numbers collections apart from
/// scene objects).
pub const COLLECTION_BASE: i64 = 2_000_000;

/// What a handle names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Object {
    /// The robot's base link frame.
    RobotBase,
    /// A link.
    Link(LinkId),
    /// Actuated joint `i` (`q[i]`).
    Joint(usize),
    /// The tool centre point.
    Tcp,
    /// Co-worker `i` (its reference point on the floor, facing its
    /// heading).
    Coworker(usize),
    /// One body part of co-worker `i`.
    Part(usize, BodyPart),
    /// Every link of the robot (collection `robot`).
    RobotCollection,
    /// Every part of every co-worker (collection `coworker`).
    CoworkerCollection,
}

/// One entry of the tree.
#[derive(Debug, Clone, PartialEq)]
pub struct Entry {
    /// Its handle.
    pub handle: i64,
    /// Its full path (`/fanuc_m710ic50/joint_1`), or for a collection its
    /// name.
    pub path: String,
    /// Its alias: the last part of the path.
    pub alias: String,
    /// What it is.
    pub object: Object,
}

/// Every object and collection of a cell, by handle.
#[derive(Debug, Clone, PartialEq)]
pub struct Tree {
    entries: Vec<Entry>,
}

/// CoppeliaSim's name for the co-worker.
pub const COWORKER: &str = "Bill";

impl Tree {
    /// The tree of a robot and `coworkers` co-workers.
    pub fn new(robot: &RobotModel, coworkers: usize) -> Self {
        let root = format!("/{}", robot.name);
        let mut entries = Vec::new();
        let mut push = |path: String, object: Object| {
            let last = path.rsplit('/').next().unwrap_or(&path);
            let alias = last.split('[').next().unwrap_or(last).to_string();
            let handle = match object {
                Object::RobotCollection => COLLECTION_BASE,
                Object::CoworkerCollection => COLLECTION_BASE + 1,
                _ => entries.iter().filter(|e: &&Entry| e.handle < COLLECTION_BASE).count() as i64 + 1,
            };
            entries.push(Entry { handle, path, alias, object });
        };
        push(root.clone(), Object::RobotBase);
        let joint_names: Vec<&str> = (0..robot.dof()).map(|i| robot.dof_name(i)).collect();
        for (i, name) in joint_names.iter().enumerate() {
            push(format!("{root}/{name}"), Object::Joint(i));
        }
        for (i, link) in robot.links().iter().enumerate() {
            let taken = joint_names.contains(&link.name.as_str()) || link.name == "tcp";
            let name = if taken { format!("link:{}", link.name) } else { link.name.clone() };
            push(format!("{root}/{name}"), Object::Link(LinkId(i)));
        }
        push(format!("{root}/tcp"), Object::Tcp);
        for i in 0..coworkers {
            let person = if i == 0 { format!("/{COWORKER}") } else { format!("/{COWORKER}[{i}]") };
            push(person.clone(), Object::Coworker(i));
            for part in BodyPart::ALL {
                push(format!("{person}/{}", part.name()), Object::Part(i, part));
            }
        }
        push("robot".into(), Object::RobotCollection);
        push("coworker".into(), Object::CoworkerCollection);
        Self { entries }
    }

    /// The entry of a handle.
    pub fn get(&self, handle: i64) -> Option<&Entry> {
        self.entries.iter().find(|e| e.handle == handle)
    }

    /// The handle of a path (`/fanuc_m710ic50/joint_1`; CoppeliaSim's
    /// first-match index `[0]` is accepted after any name, `/Bill[0]/head`
    /// being `/Bill/head`), or of a collection's name.
    pub fn find(&self, path: &str) -> Option<&Entry> {
        let path = path.trim().replace("[0]", "");
        self.entries.iter().find(|e| e.path == path)
    }

    /// The handle of what holds a link.
    pub fn link(&self, link: LinkId) -> i64 {
        self.entries.iter().find(|e| e.object == Object::Link(link)).map_or(-1, |e| e.handle)
    }

    /// The handle of co-worker `person`'s body part; of the co-worker
    /// itself for `None` (a point of a perceived cloud, whose part is
    /// unknown).
    pub fn part(&self, person: usize, part: Option<BodyPart>) -> i64 {
        let object = part.map_or(Object::Coworker(person), |p| Object::Part(person, p));
        self.entries.iter().find(|e| e.object == object).map_or(-1, |e| e.handle)
    }

    /// The handle of actuated joint `i`.
    pub fn joint(&self, i: usize) -> i64 {
        self.entries.iter().find(|e| e.object == Object::Joint(i)).map_or(-1, |e| e.handle)
    }

    /// Every entry, in handle order (objects, then collections).
    pub fn entries(&self) -> &[Entry] {
        &self.entries
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paths_and_handles_of_the_fanuc_cell() {
        let robot = crate::robot::load(
            &crate::robot::RobotSource { model: "builtin:fanuc_m710ic50".into(), ..Default::default() },
            std::path::Path::new(""),
        )
        .unwrap();
        let tree = Tree::new(&robot, 2);
        let j1 = tree.find("/fanuc_m710ic50/joint_1").unwrap();
        assert_eq!(j1.object, Object::Joint(0));
        assert_eq!(j1.alias, "joint_1");
        assert_eq!(tree.find("/fanuc_m710ic50/joint_1[0]").unwrap().handle, j1.handle);
        assert_eq!(tree.find("/fanuc_m710ic50").unwrap().handle, 1);
        assert_eq!(tree.find("/fanuc_m710ic50/tcp").unwrap().object, Object::Tcp);
        assert_eq!(tree.find("/Bill/head").unwrap().object, Object::Part(0, BodyPart::Head));
        assert_eq!(tree.find("/Bill[0]/head").unwrap().object, Object::Part(0, BodyPart::Head));
        let second = tree.find("/Bill[1]").unwrap();
        assert_eq!((second.object, second.alias.as_str()), (Object::Coworker(1), "Bill"));
        assert_eq!(tree.find("/Bill[1]/hand_left").unwrap().object, Object::Part(1, BodyPart::HandLeft));
        assert!(tree.find("/Bill[2]").is_none());
        assert_eq!(tree.find("robot").unwrap().handle, COLLECTION_BASE);
        assert!(tree.find("/nothing").is_none());
        // Handles are unique.
        let mut handles: Vec<i64> = tree.entries().iter().map(|e| e.handle).collect();
        handles.sort_unstable();
        handles.dedup();
        assert_eq!(handles.len(), tree.entries().len());
    }
}
