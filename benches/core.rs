//! Benchmarks of the simulation core. See benches/README.md for what each
//! measures and BENCHMARKS.md for the figures.

use std::hint::black_box;
use std::path::{Path, PathBuf};

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use safecell::geometry::{DistanceQuery, GeometryLevel, RobotGeometry};
use safecell::human::gait::pose_body;
use safecell::human::{Body, Mannequin, MotionSample};
use safecell::math::DVec2;
use safecell::robot::{self, KinematicState, PackageMap, RobotModel, RobotSource, forward_kinematics};
use safecell::runner::run_to_dir;
use safecell::scenario::Scenario;
use safecell::sim::World;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn fanuc() -> RobotModel {
    robot::load(&RobotSource { model: "builtin:fanuc_m710ic50".into(), ..Default::default() }, Path::new(""))
        .expect("builtin")
}

/// The FANUC at its resting pose and a walking co-worker `gap` metres in
/// front of the TCP.
fn scene(model: &RobotModel, x: f64) -> (KinematicState, Body) {
    let mut kin = KinematicState::new(model);
    forward_kinematics(model, &[0.0, 0.0, 0.0, 0.0, -std::f64::consts::FRAC_PI_2, 0.0], &mut kin);
    let mut body = Body::empty();
    let sample = MotionSample {
        position: DVec2::new(x, 0.1),
        heading: std::f64::consts::PI,
        speed: 0.3,
        velocity: DVec2::new(-0.3, 0.0),
        distance: 3.3,
    };
    pose_body(&Mannequin::new(1.75), &sample, &mut body);
    (kin, body)
}

fn distance(c: &mut Criterion) {
    let model = fanuc();
    let geometry = RobotGeometry::new(&model).unwrap();
    let mut group = c.benchmark_group("distance");
    for (label, x) in [("near", 1.9), ("far", 3.0)] {
        let (kin, body) = scene(&model, x);
        for level in [GeometryLevel::Capsules, GeometryLevel::Exact] {
            let mut q = DistanceQuery::new(&geometry, level);
            let name = format!("fanuc_{}_{label}", if level == GeometryLevel::Capsules { "capsules" } else { "exact" });
            group.bench_function(name, |b| {
                b.iter(|| black_box(q.min_distance(&geometry, black_box(kin.link_poses()), black_box(&body))))
            });
        }
        // The previous exact algorithm, for the comparison (issue 25).
        let mut q = DistanceQuery::new(&geometry, GeometryLevel::Exact);
        group.bench_function(format!("fanuc_exact_pairwise_{label}"), |b| {
            b.iter(|| black_box(q.min_distance_pairwise(&geometry, black_box(kin.link_poses()), black_box(&body))))
        });
    }
    // Triangle meshes with their BVH (STL, OBJ, DAE links).
    let mut packages = PackageMap::new();
    packages.insert("mesh_arm", root().join("tests/fixtures/urdf/mesh_arm"));
    let arm = robot::load(
        &RobotSource {
            model: root().join("tests/fixtures/urdf/mesh_arm/mesh_arm.urdf").display().to_string(),
            packages,
            ..Default::default()
        },
        Path::new(""),
    )
    .unwrap();
    let arm_geometry = RobotGeometry::new(&arm).unwrap();
    let mut kin = KinematicState::new(&arm);
    forward_kinematics(&arm, &[0.3, 0.6, 0.4], &mut kin);
    let (_, body) = scene(&model, 0.7);
    let mut q = DistanceQuery::new(&arm_geometry, GeometryLevel::Exact);
    group.bench_function("mesh_arm_exact", |b| {
        b.iter(|| black_box(q.min_distance(&arm_geometry, black_box(kin.link_poses()), black_box(&body))))
    });
    group.bench_function("mesh_arm_exact_pairwise", |b| {
        b.iter(|| black_box(q.min_distance_pairwise(&arm_geometry, black_box(kin.link_poses()), black_box(&body))))
    });
    xarm7(&mut group);
    group.finish();
}

/// example-robot-data's xArm7 (41 096 collision triangles) at three moments
/// of tests/fixtures/xarm7_approach.toml.in: capsules, the previous exact
/// algorithm (each pair through parry), and the branch and bound, cold (no
/// recent answer) and warm (as in a run: the previous step's answer
/// first). Needs `SAFECELL_ROBOT_DATA` (example-robot-data's share folder);
/// without it these are left out with a note.
fn xarm7(group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>) {
    let Some(data) = std::env::var_os("SAFECELL_ROBOT_DATA") else {
        eprintln!("note: SAFECELL_ROBOT_DATA is unset: the distance/xarm7_* benches are left out");
        return;
    };
    let template = std::fs::read_to_string(root().join("tests/fixtures/xarm7_approach.toml.in")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("xarm7.toml");
    std::fs::write(&path, template.replace("@ERD@", &data.to_string_lossy())).unwrap();
    let scenario = Scenario::load(&path, &[]).unwrap();
    let mut world = World::from_scenario(&scenario).unwrap();
    let model = world.shared_model().clone();
    let geometry = model.geometry();
    // (d_min, on a mesh, the poses before and at the step, the bodies).
    let mut steps = Vec::new();
    let mut previous = (world.frame().link_poses.to_vec(), world.frame().bodies[0]);
    for _ in 0..scenario.steps {
        world.step();
        let f = world.frame();
        let now = (f.link_poses.to_vec(), f.bodies[0]);
        let on_mesh = geometry.elements()[f.proximity.element].tree.is_some();
        steps.push((f.proximity.distance, on_mesh, std::mem::replace(&mut previous, now.clone()), now));
    }
    let pick = |lo: f64, hi: f64| {
        steps
            .iter()
            .filter(|s| s.1 && s.0 >= lo && s.0 < hi)
            .min_by(|a, b| a.0.total_cmp(&b.0))
            .expect("the approach has a step in range")
    };
    // Near: the closest approach to a mesh; mid: inside d0 = 0.7 m; far:
    // beyond it.
    for (label, (d, _, before, (poses, body))) in
        [("near", pick(0.0, 1.0)), ("mid", pick(0.4, 1.0)), ("far", pick(1.4, 9.0))]
    {
        eprintln!("distance/xarm7_*_{label}: d_min {d:.3} m");
        let mut q = DistanceQuery::new(geometry, GeometryLevel::Capsules);
        group.bench_function(format!("xarm7_capsules_{label}"), |b| {
            b.iter(|| black_box(q.min_distance(geometry, black_box(poses), black_box(body))))
        });
        let mut q = DistanceQuery::new(geometry, GeometryLevel::Exact);
        group.bench_function(format!("xarm7_exact_pairwise_{label}"), |b| {
            b.iter(|| black_box(q.min_distance_pairwise(geometry, black_box(poses), black_box(body))))
        });
        group.bench_function(format!("xarm7_exact_cold_{label}"), |b| {
            b.iter_batched_ref(
                || DistanceQuery::new(geometry, GeometryLevel::Exact),
                |q| black_box(q.min_distance(geometry, black_box(poses), black_box(body))),
                BatchSize::SmallInput,
            )
        });
        group.bench_function(format!("xarm7_exact_warm_{label}"), |b| {
            b.iter_batched_ref(
                || {
                    let mut q = DistanceQuery::new(geometry, GeometryLevel::Exact);
                    q.min_distance(geometry, &before.0, &before.1);
                    q
                },
                |q| black_box(q.min_distance(geometry, black_box(poses), black_box(body))),
                BatchSize::SmallInput,
            )
        });
    }
}

fn world_at(name: &str, t: f64, overrides: &[&str]) -> World {
    let overrides: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let scenario = Scenario::load(&root().join("scenarios").join(name), &overrides).unwrap();
    let mut world = World::from_scenario(&scenario).unwrap();
    for _ in 0..(t / scenario.dt).round() as u64 {
        world.step();
    }
    world
}

fn step(c: &mut Criterion) {
    let mut group = c.benchmark_group("control_step");
    // Test 1 at 36 s: the co-worker is inside d0, repulsion active.
    for (label, name, t) in [
        ("test1_repelling", "test1.toml", 36.4),
        ("test1_idle", "test1.toml", 1.0),
        ("test3_pick_and_place", "test3.toml", 30.0),
        // The 7-joint cobot (null space on, pedestal, two co-workers, the
        // fixture clearance): at 9.5 s co-worker 2 is inside d0.
        ("cobot_bench_repelling", "cobot_bench.toml", 9.5),
        ("cobot_bench_idle", "cobot_bench.toml", 2.0),
    ] {
        let world = world_at(name, t, &[]);
        group.bench_function(label, |b| {
            b.iter_batched_ref(
                || world.clone(),
                |w| {
                    w.step();
                    black_box(w.frame().proximity.distance)
                },
                BatchSize::SmallInput,
            )
        });
    }
    // The step as a run loop takes it, its buffers and carried bounds warm:
    // runs of 1 000 consecutive steps (the second of the scenario from the
    // same moment) timed together, the world cloned between runs outside
    // the timing. The figure is per step.
    for (label, name, t) in
        [("cobot_bench_repelling_1s_run", "cobot_bench.toml", 9.5), ("test3_pick_and_place_1s_run", "test3.toml", 30.0)]
    {
        let world = world_at(name, t, &[]);
        group.bench_function(label, |b| {
            b.iter_custom(|iters| {
                let mut total = std::time::Duration::ZERO;
                let mut left = iters;
                while left > 0 {
                    let run = left.min(1000);
                    let mut w = world.clone();
                    let start = std::time::Instant::now();
                    for _ in 0..run {
                        w.step();
                    }
                    total += start.elapsed();
                    black_box(w.frame().proximity.distance);
                    left -= run;
                }
                total
            })
        });
    }
    // The strategies side by side, in the crowded Test 3 at a moment when
    // the co-worker is within d0 of several links.
    for (label, set) in [
        ("paper", "controller.strategy=paper"),
        ("multi_point", "controller.strategy=multi_point"),
        ("ssm_scaling", "controller.strategy=ssm_scaling"),
        ("predictive", "controller.strategy=predictive"),
        ("paper_monitor_every_link", "safety.monitor=every_link"),
    ] {
        let world = world_at("test3_crowded.toml", 8.0, &[set]);
        group.bench_function(format!("test3_crowded_{label}"), |b| {
            b.iter_batched_ref(
                || world.clone(),
                |w| {
                    w.step();
                    black_box(w.frame().ssm.margin)
                },
                BatchSize::SmallInput,
            )
        });
    }
    group.finish();
}

fn episode(c: &mut Criterion) {
    let mut group = c.benchmark_group("episode");
    group.sample_size(10);
    let scenario = Scenario::load(&root().join("scenarios/test1.toml"), &[]).unwrap();
    let dir = tempfile::tempdir().unwrap();
    group.bench_function("test1_60s_trace_written", |b| {
        b.iter(|| {
            black_box(
                run_to_dir(&scenario, dir.path(), Default::default(), &mut |_| {}, &mut |_| {})
                    .unwrap()
                    .summary
                    .min_distance_m,
            )
        })
    });
    // The same run writing trace.parquet (issue 24).
    let mut parquet = scenario.clone();
    parquet.trace_format = safecell::scenario::TraceFormatSpec::Parquet;
    let dir_parquet = tempfile::tempdir().unwrap();
    group.bench_function("test1_60s_parquet_written", |b| {
        b.iter(|| {
            black_box(
                run_to_dir(&parquet, dir_parquet.path(), Default::default(), &mut |_| {}, &mut |_| {})
                    .unwrap()
                    .summary
                    .min_distance_m,
            )
        })
    });
    // What a sweep runs per episode: 120 s of Test 3, summary only.
    let t3 = Scenario::load(&root().join("scenarios/test3.toml"), &[]).unwrap();
    group.bench_function("test3_120s_summary_only", |b| {
        b.iter(|| black_box(safecell::runner::simulate(&t3).unwrap().min_distance_m))
    });
    group.finish();
}

fn sweep(c: &mut Criterion) {
    // Throughput of `safecell sweep` on both cores: 8 Test-3 episodes
    // (120 s each) on 2 threads per iteration.
    let mut group = c.benchmark_group("sweep");
    group.sample_size(10);
    let plan = safecell::sweep::SweepPlan::new(safecell::sweep::SweepConfig {
        scenario: root().join("scenarios/test3.toml"),
        overrides: vec![],
        packages: vec![],
        runs: 8,
        seed: 1,
        vary: vec![],
        jobs: 2,
        shard: safecell::sweep::Shard::ALL,
    })
    .unwrap();
    group.bench_function("test3_8_episodes_2_threads", |b| b.iter(|| black_box(plan.run(&|| {}).unwrap().len())));
    group.finish();
}

fn falsify(c: &mut Criterion) {
    // A search's evaluations against a sweep's episodes, side by side on
    // the crowded cell, 2 threads, 14 episodes each: one CMA-ES generation
    // of the default 8-waypoint space (λ = 4 + ⌊3 ln 32⌋ = 14) against 14
    // random co-workers. The search's journal, files and replay are per
    // search, not per evaluation, and are left out.
    let mut group = c.benchmark_group("falsify");
    group.sample_size(10);
    let scenario = root().join("scenarios/test3_crowded.toml");
    let sweep = safecell::sweep::SweepPlan::new(safecell::sweep::SweepConfig {
        scenario: scenario.clone(),
        overrides: vec![],
        packages: vec![],
        runs: 14,
        seed: 1,
        vary: vec![],
        jobs: 2,
        shard: safecell::sweep::Shard::ALL,
    })
    .unwrap();
    group.bench_function("crowded_sweep_14_episodes_2_threads", |b| {
        b.iter(|| black_box(sweep.run(&|| {}).unwrap().len()))
    });
    use safecell::falsify::{FalsifyConfig, FalsifyPlan, Method, Objective, search};
    let plan = FalsifyPlan::new(FalsifyConfig {
        scenario,
        overrides: vec![],
        packages: vec![],
        budget: 14,
        objective: Objective::SsmMargin,
        method: Method::Cmaes,
        seed: 1,
        jobs: 2,
        waypoints: 8,
        bounds: vec![],
    })
    .unwrap();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    group.bench_function("crowded_cmaes_14_evaluations_2_threads", |b| {
        b.iter(|| {
            let evaluate = |u: &[f64]| plan.evaluate(u).0.robustness;
            let mut n = 0;
            let mut count = |p: &[search::Point]| {
                n += p.len();
                Ok(())
            };
            search::run(
                Method::Cmaes,
                plan.space().dim(),
                14,
                1,
                &pool,
                search::Hooks { evaluate: &evaluate, generation: &mut count },
            )
            .unwrap();
            black_box(n)
        })
    });
    group.finish();
}

/// A sweep episode of a URDF arm with mesh files (STL, OBJ, DAE) and a
/// random co-worker: its setup from the combination's shared cell model
/// (what a sweep does), its setup with the model rebuilt from the scenario
/// text (what it did before: the TOML read and validated again, the URDF
/// parsed, every mesh loaded), and its 2 s of simulation, for scale.
fn sweep_episode(c: &mut Criterion) {
    use std::sync::Arc;
    let fixture = root().join("tests/fixtures/urdf/mesh_arm");
    let text = format!(
        "[sim]\nduration = 2.0\n[robot]\nmodel = \"{}\"\npackage_paths = {{ mesh_arm = \"{}\" }}\n\
         [human]\nmotion = \"random\"\nfrom = [1.0, 0.0]\narea = {{ min = [0.6, -0.5], max = [1.4, 0.5] }}\n",
        fixture.join("mesh_arm.urdf").display(),
        fixture.display()
    );
    let path = root().join("benches/mesh_arm_sweep.toml");
    let scenario = Scenario::from_str(&text, &path, &[]).unwrap();
    let shared = Arc::new(safecell::sim::CellModel::headless(&scenario).unwrap());
    let mut group = c.benchmark_group("sweep_episode");
    let mut seed = 0u64;
    group.bench_function("mesh_arm_setup_shared_model", |b| {
        b.iter(|| {
            seed += 1;
            black_box(Arc::new(shared.with_walk_seed(seed)))
        })
    });
    let mut seed = 0u64;
    group.bench_function("mesh_arm_setup_rebuilt_model", |b| {
        b.iter(|| {
            seed += 1;
            let s = Scenario::from_str(&text, &path, &[format!("human.seed={seed}")]).unwrap();
            black_box(Arc::new(safecell::sim::CellModel::from_scenario(&s).unwrap()))
        })
    });
    let episode = Arc::new(shared.with_walk_seed(7));
    group.bench_function("mesh_arm_2s_simulation", |b| {
        b.iter(|| black_box(safecell::runner::simulate_model(Arc::clone(&episode)).min_distance_m))
    });
    group.finish();
}

criterion_group!(benches, distance, step, episode, sweep, falsify, sweep_episode);
criterion_main!(benches);
