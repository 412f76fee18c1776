//! Benchmarks of perception (issue 21). See benches/README.md for what
//! each measures and BENCHMARKS.md for the figures.
//!
//! * `depth_image_320x240`: one capture of `corner_left` in
//!   `scenarios/test3_sensed.toml` (Test 3's cell, the co-worker in front
//!   of the robot), cast, noised and filtered, on a one-thread pool;
//! * `cast_only_320x240`: the cast alone, same camera, same pool;
//! * `self_filter_and_distance_20k`: a 20 000-point cloud (the co-worker's
//!   body sampled, plus points on the robot) cleared of the robot's points
//!   and measured against the robot, one thread;
//! * `episode_test3_sensed_120s`: the whole 120 s episode headless, on the
//!   machine's threads (sample size 10).

use std::hint::black_box;
use std::path::Path;

use criterion::{Criterion, criterion_group, criterion_main};
use safecell::perception::capture::{self, DepthScratch, Truth};
use safecell::perception::{Caster, Cloud, DepthImage, Mount, PerceivedCoworker, PerceivedQuery, SensorKind};
use safecell::scenario::Scenario;
use safecell::sim::{CellModel, World};

fn test3_sensed(overrides: &[String]) -> Scenario {
    Scenario::load(Path::new(concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/test3_sensed.toml")), overrides)
        .expect("scenario")
}

fn one_thread() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("pool")
}

fn depth(c: &mut Criterion) {
    // The cell 2 s in: the co-worker in front of the robot.
    let scenario = test3_sensed(&["sim.duration=2".into()]);
    let model = CellModel::headless(&scenario).expect("model");
    let mut world = World::new(std::sync::Arc::new(model));
    for _ in 0..2000 {
        world.step();
    }
    let model = world.model();
    let frame = world.frame();
    let perception = model.perception().expect("sensors");
    let sensor = &perception.sensors()[0];
    let (SensorKind::Depth(camera), Mount::Fixed(pose)) = (&sensor.kind, &sensor.mount) else {
        panic!("corner_left is a fixed depth camera")
    };
    let mut query = PerceivedQuery::new(model.geometry());
    let robot = query.place(model.geometry(), frame.link_poses).to_vec();
    let statics: Vec<_> =
        perception.fixtures().iter().map(|b| safecell::perception::camera::Primitive::Box(*b)).collect();
    let background = Caster::default().background(&camera.intrinsics, pose, &statics);
    let truth = Truth { robot: &robot, bodies: frame.bodies, fixtures: perception.fixtures() };
    let pool = one_thread();
    let mut group = c.benchmark_group("perception");
    let mut scratch = DepthScratch::default();
    let mut image = DepthImage::new(0, 0);
    group.bench_function("depth_image_320x240", |b| {
        b.iter(|| {
            pool.install(|| {
                black_box(capture::depth(
                    camera,
                    pose,
                    Some(&background),
                    &truth,
                    perception.filters(),
                    sensor.seed,
                    7,
                    &mut scratch,
                    &mut image,
                ))
            })
        })
    });
    let mut caster = Caster::default();
    let mut prims: Vec<_> = robot.iter().map(|c| safecell::perception::camera::Primitive::Capsule(*c)).collect();
    prims.extend(frame.bodies[0].parts.iter().map(|c| safecell::perception::camera::Primitive::Capsule(*c)));
    group.bench_function("cast_only_320x240", |b| {
        b.iter(|| pool.install(|| caster.cast(&camera.intrinsics, pose, &prims, Some(&background), &mut image)))
    });

    // 20 000 points: 16 000 on the co-worker's parts, 4 000 on the robot.
    let mut points = Vec::with_capacity(20_000);
    let mut x = 0x9e37_79b9_7f4a_7c15u64;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    };
    let on = |c: &safecell::geometry::Capsule, next: &mut dyn FnMut() -> f64| {
        let axis = c.a + (c.b - c.a) * next();
        let d =
            safecell::math::DVec3::new(next() - 0.5, next() - 0.5, next() - 0.5).normalize_or(safecell::math::DVec3::Z);
        axis + d * c.radius
    };
    for i in 0..16_000 {
        points.push(on(&frame.bodies[0].parts[i % 16], &mut next));
    }
    for i in 0..4_000 {
        points.push(on(&robot[i % robot.len()], &mut next));
    }
    let cloud = Cloud::new(points, safecell::perception::cloud::CELL);
    group.bench_function("self_filter_and_distance_20k", |b| {
        b.iter(|| {
            let mut seen = PerceivedCoworker { cloud: cloud.clone(), ..Default::default() };
            seen.cloud.remove_near(&robot, 0.05);
            black_box(query.min_distance(model.geometry(), frame.link_poses, &seen, 0.0))
        })
    });
    group.finish();
}

fn episode(c: &mut Criterion) {
    let scenario = test3_sensed(&[]);
    let model = std::sync::Arc::new(CellModel::headless(&scenario).expect("model"));
    let mut group = c.benchmark_group("perception");
    group.sample_size(10);
    group.bench_function("episode_test3_sensed_120s", |b| {
        b.iter(|| black_box(safecell::runner::simulate_model(std::sync::Arc::clone(&model))))
    });
    group.finish();
}

criterion_group!(benches, depth, episode);
criterion_main!(benches);
