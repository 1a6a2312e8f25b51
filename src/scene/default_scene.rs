//! The built-in demo assembly, for runs without a model file: a two-stage
//! spur gearbox, a motor driving a pump, and a flanged pipe run with a valve,
//! all bolted to one base plate.
//!
//! **Z is up.** Units are millimetres. The base plate's underside lies on
//! z = 0 and the assembly fills about x 20..410, y 20..300, z 0..245, on
//! purpose away from the origin so that rebasing on the scene centre matters.
//! Parts face many directions (shafts along Y, the motor along X, the riser
//! along Z, diagonal struts, bolts on all three axes) and mix flat, faceted
//! and round surfaces, which is what per-object gradient shading needs to be
//! judged on. Everything is computed, nothing random: the scene is the same
//! on every run.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, TAU};

use glam::{DAffine3, DMat3, DQuat, DVec3};

use super::shapes::{self, Mesh};
use super::{Scene, SceneBuilder};

const X: DVec3 = DVec3::X;
const Y: DVec3 = DVec3::Y;
const Z: DVec3 = DVec3::Z;

/// Top face of the base plate: everything stands on it.
const DECK: f64 = 12.0;
/// Segments around round parts: smooth enough to shade as round.
const SEG: u32 = 40;
const PIPE_R: f64 = 12.0;
const PIPE_BORE: f64 = 9.0;
const BEND_R: f64 = 30.0;

pub fn default_scene() -> Scene {
    let mut parts = Parts(SceneBuilder::new("default assembly"));
    parts.at(
        "base_plate",
        shapes::cuboid(v(390.0, 280.0, DECK)),
        v(215.0, 160.0, DECK / 2.0),
    );
    gearbox(&mut parts);
    pump_and_motor(&mut parts);
    pipe_run(&mut parts);
    let mut scene = parts.0.build();
    scene.up = DVec3::Z;
    scene
}

fn v(x: f64, y: f64, z: f64) -> DVec3 {
    DVec3::new(x, y, z)
}

/// Local +Z turned onto `axis`, then spun by `spin` about it, origin at `at`.
fn pose(axis: DVec3, spin: f64, at: DVec3) -> DAffine3 {
    let turn = DQuat::from_rotation_arc(Z, axis.normalize()) * DQuat::from_rotation_z(spin);
    DAffine3::from_rotation_translation(turn, at)
}

/// The pose and length of a centred Z-axis shape spanning `a` to `b`.
fn span(a: DVec3, b: DVec3) -> (DAffine3, f64) {
    (pose(b - a, 0.0, (a + b) * 0.5), a.distance(b))
}

struct Parts(SceneBuilder);

impl Parts {
    fn add(&mut self, name: impl Into<String>, mesh: Mesh) {
        self.0.add_object(name, None, vec![mesh.into_primitive()]);
    }

    fn at(&mut self, name: impl Into<String>, mesh: Mesh, at: DVec3) {
        self.add(name, mesh.transformed(&DAffine3::from_translation(at)));
    }

    fn place(&mut self, name: impl Into<String>, mesh: Mesh, axis: DVec3, spin: f64, at: DVec3) {
        self.add(name, mesh.transformed(&pose(axis, spin, at)));
    }

    fn rod(&mut self, name: impl Into<String>, a: DVec3, b: DVec3, r: f64) {
        let (pose, len) = span(a, b);
        self.add(name, shapes::cylinder(r, len, SEG).transformed(&pose));
    }

    fn pipe(&mut self, name: impl Into<String>, a: DVec3, b: DVec3) {
        let (pose, len) = span(a, b);
        self.add(name, shapes::tube(PIPE_R, PIPE_BORE, len, SEG).transformed(&pose));
    }

    /// A square-section beam; the minimal rotation onto its direction keeps
    /// one side parallel to the plane it leans in.
    fn beam(&mut self, name: impl Into<String>, a: DVec3, b: DVec3, side: f64) {
        let (pose, len) = span(a, b);
        self.add(name, shapes::cuboid(v(side, side, len)).transformed(&pose));
    }

    /// An elbow continuing a pipe that ends at `start` heading `dir_in`,
    /// turning onto `dir_out`; it ends `BEND_R` further along both.
    fn elbow(&mut self, name: impl Into<String>, start: DVec3, dir_in: DVec3, dir_out: DVec3) {
        let d_in = dir_in.normalize();
        let u = (dir_out - d_in * dir_out.dot(d_in)).normalize();
        // shapes::elbow starts at (R, 0, 0) heading +Y and bends towards −X.
        let frame = DMat3::from_cols(-u, d_in, (-u).cross(d_in));
        let m = DAffine3::from_mat3_translation(frame, start + u * BEND_R);
        let mesh = shapes::elbow(PIPE_R, BEND_R, d_in.angle_between(dir_out), 24, 12);
        self.add(name, mesh.transformed(&m));
    }

    /// `count` M6-ish bolts on a circle round `centre`, heads resting on the
    /// surface through `centre` whose outward normal is `out`.
    fn bolt_ring(&mut self, prefix: &str, centre: DVec3, out: DVec3, radius: f64, count: u32, phase: f64) {
        let turn = DQuat::from_rotation_arc(Z, out.normalize());
        for k in 0..count {
            let a = phase + TAU * k as f64 / count as f64;
            let at = centre + turn * (v(a.cos(), a.sin(), 0.0) * radius);
            self.place(
                format!("{prefix}_{}", k + 1),
                shapes::bolt(10.0, 5.0, 3.0, 16.0, 12),
                out,
                0.0,
                at,
            );
        }
    }
}

/// A spur gear by module and tooth count, so that gears of one module mesh
/// at a centre distance of module·(z1 + z2)/2.
fn spur(module: f64, teeth: u32, width: f64, bore: f64) -> Mesh {
    let pitch_r = module * teeth as f64 / 2.0;
    shapes::gear(pitch_r - 1.25 * module, pitch_r + module, teeth, width, bore)
}

/// Spin about `axis` that turns a tooth of a gear (or, for `gap`, the middle
/// of a gap) towards `towards`, so that neighbouring gears interleave.
fn mesh_spin(axis: DVec3, teeth: u32, towards: DVec3, gap: bool) -> f64 {
    let local = DQuat::from_rotation_arc(Z, axis.normalize()).inverse() * towards;
    let half_pitch = if gap { TAU / teeth as f64 / 2.0 } else { 0.0 };
    local.y.atan2(local.x) + half_pitch
}

/// Two side plates standing in XZ planes, shafts along Y through them, and
/// two gear stages between them (module 3): input 14 → 30, then 12 → 24.
fn gearbox(p: &mut Parts) {
    let plate = shapes::cuboid(v(190.0, 10.0, 160.0));
    p.at("gearbox_plate_front", plate.clone(), v(135.0, 85.0, DECK + 80.0));
    p.at("gearbox_plate_rear", plate, v(135.0, 180.0, DECK + 80.0));
    for (k, (x, z)) in [(50.0, 25.0), (220.0, 25.0), (50.0, 162.0), (220.0, 162.0)]
        .into_iter()
        .enumerate()
    {
        p.rod(format!("gearbox_tie_rod_{}", k + 1), v(x, 80.0, z), v(x, 185.0, z), 6.0);
    }
    // Angle brackets hold the plates down: upright leg against the plate's
    // outer face, foot on the deck pointing away from the box.
    let brackets = [
        ("bracket_front_1", 125.0, 80.0, -FRAC_PI_2),
        ("bracket_front_2", 210.0, 80.0, -FRAC_PI_2),
        ("bracket_rear_1", 60.0, 185.0, FRAC_PI_2),
        ("bracket_rear_2", 210.0, 185.0, FRAC_PI_2),
    ];
    for (name, x, y, turn) in brackets {
        let m = DAffine3::from_rotation_translation(DQuat::from_rotation_z(turn), v(x, y, DECK));
        p.add(name, shapes::l_bracket(40.0, 30.0, 6.0, 30.0).transformed(&m));
    }

    let (input, inter, output) = ((75.0, 120.0, 8.0), (141.0, 120.0, 10.0), (141.0, 66.0, 10.0));
    let on = |(x, z, _): (f64, f64, f64), y: f64| v(x, y, z);
    // The output shaft starts behind stage 1 so the large gear's teeth clear it.
    p.rod("shaft_input", on(input, 30.0), on(input, 200.0), input.2);
    p.rod("shaft_intermediate", on(inter, 74.0), on(inter, 191.0), inter.2);
    p.rod("shaft_output", on(output, 135.0), on(output, 265.0), output.2);
    let bushes = [
        ("bearing_bush_input_front", input, 77.0),
        ("bearing_bush_input_rear", input, 188.0),
        ("bearing_bush_intermediate_front", inter, 77.0),
        ("bearing_bush_intermediate_rear", inter, 188.0),
        ("bearing_bush_output_rear", output, 188.0),
    ];
    for (name, shaft, y) in bushes {
        p.place(
            name,
            shapes::tube(shaft.2 + 8.0, shaft.2, 6.0, SEG),
            Y,
            0.0,
            on(shaft, y),
        );
    }

    // Stage 1 meshes along X, stage 2 along Z: a tooth of one gear faces a
    // gap of the other.
    let stage1 = [("gear_input", 14, input, X, false), ("gear_large", 30, inter, -X, true)];
    let stage2 = [
        ("gear_intermediate_small", 12, inter, -Z, false),
        ("gear_output", 24, output, Z, true),
    ];
    for (y, stage) in [(115.0, stage1), (150.0, stage2)] {
        for (name, teeth, shaft, towards, gap) in stage {
            let spin = mesh_spin(Y, teeth, towards, gap);
            p.place(name, spur(3.0, teeth, 20.0, shaft.2), Y, spin, on(shaft, y));
        }
    }
    p.place(
        "gear_output_drive",
        spur(3.0, 20, 12.0, output.2),
        Y,
        0.0,
        on(output, 256.0),
    );

    p.place(
        "coupling_input",
        shapes::tube(16.0, input.2, 16.0, SEG),
        Y,
        0.0,
        on(input, 38.0),
    );
    let pedestal = shapes::cuboid(v(50.0, 16.0, input.1 - DECK))
        .transformed(&DAffine3::from_translation(v(input.0, 60.0, (input.1 + DECK) / 2.0)))
        .merged(&shapes::tube(25.0, input.2, 16.0, SEG).transformed(&pose(Y, 0.0, on(input, 60.0))));
    p.add("bearing_pedestal_input", pedestal);
    let block = shapes::cuboid(v(60.0, 24.0, output.1 - DECK))
        .transformed(&DAffine3::from_translation(v(output.0, 230.0, (output.1 + DECK) / 2.0)))
        .merged(&shapes::tube(30.0, output.2, 24.0, SEG).transformed(&pose(Y, 0.0, on(output, 230.0))));
    p.add("bearing_block_output", block);
}

/// A pump and its motor on one line along X (y = 95, z = 60).
fn pump_and_motor(p: &mut Parts) {
    let axis = |x: f64| v(x, 95.0, 60.0);
    p.place("pump_body", shapes::cylinder(38.0, 50.0, SEG), X, 0.0, axis(265.0));
    p.at(
        "pump_foot",
        shapes::cuboid(v(40.0, 60.0, 16.0)),
        v(265.0, 95.0, DECK + 8.0),
    );
    p.at("pump_neck", shapes::cylinder(16.0, 16.0, SEG), v(260.0, 95.0, 96.0));
    p.at(
        "pump_outlet_flange",
        shapes::flange(28.0, PIPE_R, 6.0, SEG),
        v(260.0, 95.0, 107.0),
    );
    p.bolt_ring("bolt_pump_outlet", v(260.0, 95.0, 110.0), Z, 20.0, 4, FRAC_PI_4);

    p.rod("motor_shaft", axis(280.0), axis(330.0), 8.0);
    p.place(
        "motor_coupling",
        shapes::tube(16.0, 8.0, 20.0, SEG),
        X,
        0.0,
        axis(306.0),
    );
    p.place("motor_flange", shapes::flange(45.0, 8.0, 8.0, SEG), X, 0.0, axis(326.0));
    p.bolt_ring("bolt_motor_flange", axis(322.0), -X, 36.0, 4, FRAC_PI_4);
    p.place("motor_body", shapes::cylinder(35.0, 70.0, SEG), X, 0.0, axis(365.0));
    p.place("motor_end_cap", shapes::cylinder(26.0, 8.0, SEG), X, 0.0, axis(404.0));
    for (name, x) in [("motor_foot_a", 345.0), ("motor_foot_b", 385.0)] {
        p.at(name, shapes::cuboid(v(16.0, 60.0, 22.0)), v(x, 95.0, DECK + 11.0));
    }
}

/// From a floor flange up, back along −Y, across along −X over the motor,
/// and down into the pump, with an inline flange pair, a valve and a
/// braced support post.
fn pipe_run(p: &mut Parts) {
    let floor = v(380.0, 265.0, DECK);
    p.at(
        "pipe_flange_floor",
        shapes::flange(30.0, PIPE_R, 8.0, SEG),
        floor + Z * 4.0,
    );
    p.bolt_ring("bolt_pipe_flange_floor", floor + Z * 8.0, Z, 22.0, 6, 0.0);
    p.pipe("pipe_riser", floor, v(380.0, 265.0, 170.0));
    p.elbow("pipe_elbow_1", v(380.0, 265.0, 170.0), Z, -Y);
    p.pipe("pipe_run_y", v(380.0, 235.0, 200.0), v(380.0, 125.0, 200.0));
    let pair = shapes::flange(28.0, PIPE_R, 6.0, SEG);
    p.place("pipe_flange_y_a", pair.clone(), Y, 0.0, v(380.0, 183.0, 200.0));
    p.place("pipe_flange_y_b", pair, Y, 0.0, v(380.0, 177.0, 200.0));
    p.bolt_ring("bolt_pipe_flange_y", v(380.0, 186.0, 200.0), Y, 21.0, 4, FRAC_PI_4);
    p.elbow("pipe_elbow_2", v(380.0, 125.0, 200.0), -Y, -X);
    p.pipe("pipe_run_x", v(350.0, 95.0, 200.0), v(290.0, 95.0, 200.0));
    p.at("valve_body", shapes::cuboid(DVec3::splat(30.0)), v(320.0, 95.0, 200.0));
    p.at("valve_stem", shapes::cylinder(4.0, 24.0, SEG), v(320.0, 95.0, 227.0));
    p.at(
        "valve_handwheel",
        shapes::tube(18.0, 14.0, 4.0, SEG),
        v(320.0, 95.0, 241.0),
    );
    p.elbow("pipe_elbow_3", v(290.0, 95.0, 200.0), -X, -Z);
    p.pipe("pipe_drop", v(260.0, 95.0, 170.0), v(260.0, 95.0, 104.0));

    p.rod(
        "pipe_support_post",
        v(380.0, 150.0, DECK),
        v(380.0, 150.0, 200.0 - PIPE_R),
        8.0,
    );
    p.beam(
        "pipe_support_strut_x",
        v(330.0, 150.0, DECK),
        v(373.0, 150.0, 110.0),
        10.0,
    );
    p.beam(
        "pipe_support_strut_y",
        v(380.0, 205.0, DECK),
        v(380.0, 157.0, 110.0),
        10.0,
    );
}

#[cfg(test)]
mod tests {
    use std::collections::HashSet;

    use super::*;

    #[test]
    fn default_scene_is_a_varied_assembly() {
        let s = default_scene();
        assert!(s.objects.len() >= 40, "{} objects", s.objects.len());
        let names: HashSet<&str> = s.objects.iter().map(|o| o.name.as_str()).collect();
        assert_eq!(names.len(), s.objects.len(), "object names must be unique");

        let size = s.aabb.size();
        assert!(s.aabb.min.is_finite() && s.aabb.max.is_finite());
        assert!(size.min_element() > 100.0, "degenerate bounds {size}");
        assert!(size.cmple(v(400.0, 300.0, 250.0)).all(), "too large: {size}");
        assert!(s.aabb.min.z.abs() < 1e-9 && s.aabb.min.x > 0.0 && s.aabb.min.y > 0.0);

        // Longest OBB axes, up to sign, clustered at 10 degrees.
        let same = 10f64.to_radians().cos();
        let mut dirs: Vec<DVec3> = Vec::new();
        for o in &s.objects {
            let a = o.obb.longest_axis();
            assert!(a.is_finite() && (a.length() - 1.0).abs() < 1e-6);
            if dirs.iter().all(|d| d.dot(a).abs() < same) {
                dirs.push(a);
            }
        }
        assert!(dirs.len() >= 3, "only {} distinct long-axis directions", dirs.len());
    }

    #[test]
    fn default_scene_is_deterministic() {
        let (a, b) = (default_scene(), default_scene());
        assert_eq!(a.positions, b.positions);
        assert_eq!(a.indices, b.indices);
        let names = |s: &Scene| s.objects.iter().map(|o| o.name.clone()).collect::<Vec<_>>();
        assert_eq!(names(&a), names(&b));
    }
}
