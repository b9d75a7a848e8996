//! Kinematics per control step on the HRP-2-class model: forward kinematics alone, and forward
//! kinematics + every site Jacobian + the CoM Jacobian (the unit of work the stack of tasks needs
//! each step). MuJoCo's own calls for the same work are timed by `bench/kinematics_vs_mujoco.py`;
//! bench/README.md ("Kinematics") has both and their ratio.

use criterion::{Criterion, criterion_group, criterion_main};
use nalgebra::{Matrix3xX, Matrix6xX};
use std::hint::black_box;
use vigil_wholebody::kinematics::{com_jacobian, forward_kinematics, frame_jacobian};
use vigil_wholebody::{Data, Frame, Model};

const MODEL: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../datasets/robots/hrp2c/hrp2c.model.json"
);

fn kinematics(c: &mut Criterion) {
    let model = Model::from_json_file(MODEL).expect("the committed hrp2c model loads");
    let mut data = Data::new(&model);
    let q = model.keyframe("home").expect("home keyframe").clone();
    let mut jac = Matrix6xX::zeros(model.nv);
    let mut jac_com = Matrix3xX::zeros(model.nv);
    let mut group = c.benchmark_group("hrp2c kinematics");
    group.bench_function("fk", |b| {
        b.iter(|| forward_kinematics(&model, &mut data, black_box(q.as_slice())).unwrap())
    });
    group.bench_function("fk + site jacobians + com jacobian", |b| {
        b.iter(|| {
            forward_kinematics(&model, &mut data, black_box(q.as_slice())).unwrap();
            for s in 0..model.sites.len() {
                frame_jacobian(&model, &data, Frame::Site(s), &mut jac).unwrap();
                black_box(&jac);
            }
            com_jacobian(&model, &data, &mut jac_com).unwrap();
            black_box(&jac_com);
        })
    });
    group.finish();
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
