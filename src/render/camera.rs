//! Cameras: the presets and custom ones from the scenario.
//!
//! World frame: X forward from the robot towards the co-worker's usual
//! side, Y left, Z up, metres. Matrices are f32 (the GPU boundary), WebGPU
//! depth range 0..1.

use glam::{Mat4, Vec3};

/// A pinhole camera.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Camera {
    /// Eye position (m).
    pub eye: Vec3,
    /// Point looked at (m).
    pub target: Vec3,
    /// Up direction for the image.
    pub up: Vec3,
    /// Vertical field of view (rad).
    pub fov_y: f32,
}

/// The preset poses (their names are the scenario's: `scenario::CameraPreset`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Preset {
    /// Three-quarter view of the whole cell.
    Iso,
    /// Looking along −X at the robot.
    Front,
    /// Looking along +Y.
    Side,
    /// Straight down, X to the right.
    Top,
}

impl Camera {
    /// A preset's pose.
    pub fn preset(preset: Preset) -> Self {
        let c = |eye: [f32; 3], target: [f32; 3], up: [f32; 3], fov_deg: f32| Camera {
            eye: Vec3::from(eye),
            target: Vec3::from(target),
            up: Vec3::from(up),
            fov_y: fov_deg.to_radians(),
        };
        match preset {
            Preset::Iso => c([5.4, -4.3, 3.5], [1.25, 0.0, 0.75], [0.0, 0.0, 1.0], 40.0),
            Preset::Front => c([6.6, 0.0, 3.1], [1.0, 0.0, 0.85], [0.0, 0.0, 1.0], 38.0),
            Preset::Side => c([1.3, -6.5, 1.6], [1.3, 0.0, 0.95], [0.0, 0.0, 1.0], 38.0),
            Preset::Top => c([1.5, 0.0, 8.5], [1.5, 0.0, 0.0], [0.0, 1.0, 0.0], 36.0),
        }
    }

    /// View matrix (world → camera, right-handed).
    pub fn view(&self) -> Mat4 {
        glam::camera::rh::view::look_at_mat4(self.eye, self.target, self.up)
    }

    /// Projection matrix for an image of the given aspect ratio.
    pub fn projection(&self, aspect: f32) -> Mat4 {
        glam::camera::rh::proj::directx::perspective(self.fov_y, aspect, 0.05, 60.0)
    }

    /// World → clip.
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        self.projection(aspect) * self.view()
    }
}
