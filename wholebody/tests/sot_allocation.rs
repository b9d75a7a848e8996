//! The four-level step (feet + CoM / 10-D gaze / joint limits / posture), with its
//! per-step feature update, allocates nothing — on both solver paths.

mod sot_common;

use nalgebra::DVector;
use sot_common::{MODEL, feed_gaze_from, four_levels, scene};
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};
use vigil_wholebody::kinematics::forward_kinematics;
use vigil_wholebody::sot::SolveMode;
use vigil_wholebody::{Data, Model};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn the_four_level_step_does_not_allocate() {
    let model = Model::from_json_file(MODEL).unwrap();
    let mut data = Data::new(&model);
    let home = model.keyframe("home").unwrap().clone();
    forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
    let points = scene(&model, &data);
    let desired = [0.05; 10];
    let mut stack = four_levels(&model, &data, 0.3);
    let (mut qdot, mut l, mut e) = (DVector::zeros(model.nv), [0.0; 60], [0.0; 10]);
    for mode in [SolveMode::Fast, SolveMode::Reference] {
        stack.set_mode(mode);
        let before = ALLOCATIONS.load(Ordering::SeqCst);
        for _ in 0..10 {
            forward_kinematics(&model, &mut data, home.as_slice()).unwrap();
            feed_gaze_from(&mut stack, &data, &points, &desired, &mut l, &mut e);
            stack.solve(&model, &data, &mut qdot).unwrap();
        }
        let allocations = ALLOCATIONS.load(Ordering::SeqCst) - before;
        assert_eq!(
            allocations, 0,
            "{mode:?}: {allocations} allocations in 10 steps"
        );
        assert!(qdot.amax() > 0.0);
    }
}
