//! The stepping loop allocates nothing, and one System per worker thread works (the
//! design a parallel gain sweep needs).

use packed_fmu_tests::master::*;
use std::alloc::{GlobalAlloc, Layout, System as Heap};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Counts allocations made on a thread while its `COUNTING` is on (other tests run on
/// other threads; the FMUs are separate libraries with their own allocator, so only the
/// master is counted).
struct Counting;
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}
static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

// SAFETY: every block comes from and goes back to the system allocator; counting only
// bumps an atomic.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        }
        // SAFETY: the caller's layout contract is passed on unchanged to the system allocator.
        unsafe { Heap.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` above with this layout, i.e. from the system allocator.
        unsafe { Heap.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

const LOOP: &str = r#"{
    "fmus": [
        { "path": "{gain}", "name": "g", "parameters": { "k": -1.0 } },
        { "path": "{integrator}", "name": "i", "parameters": { "x0": 1.0 }, "step_multiple": 2 },
        { "path": "{gain}", "name": "c" }
    ],
    "connections": ["i.x -> g.u", "g.y -> i.u", "g.no -> c.ni", "g.bo -> c.bi"],
    "signals": [{ "to": "g.ni", "kind": "step", "time": 0.5, "after": 7 }],
    "stop_time": 1.0, "step_size": 0.001, "algorithm": "ALGORITHM"
}"#;

/// Both algorithms, with and without the initial exchange (without it, the slow `i`
/// feeds `g` only from tick 2 on: the counted steps cover the first-steps path too), over
/// the FMI 2.0 and the FMI 3.0 builds of the test FMUs (FMI 3.0's Booleans are converted
/// to C `bool` in the instance).
#[test]
fn stepping_does_not_allocate() {
    let fmi3 = LOOP
        .replace("{gain}", &fmu("fmi3/test/Gain.fmu"))
        .replace("{integrator}", &fmu("fmi3/test/Integrator.fmu"));
    for (system, algorithm, initial_exchange) in [
        (LOOP, "jacobi", true),
        (LOOP, "gauss-seidel", true),
        (LOOP, "jacobi", false),
        (LOOP, "gauss-seidel", false),
        (&fmi3, "jacobi", true),
        (&fmi3, "gauss-seidel", false),
    ] {
        let mut looped = description(&system.replace("ALGORITHM", algorithm));
        looped.initial_exchange = initial_exchange;
        let mut system = cosim::build(&looped, cosim::Options::default()).unwrap();
        system.initialize().unwrap();
        ALLOCATIONS.store(0, Ordering::Relaxed);
        COUNTING.with(|c| c.set(true));
        for _ in 0..999 {
            system.step().unwrap();
        }
        COUNTING.with(|c| c.set(false));
        assert_eq!(
            ALLOCATIONS.load(Ordering::Relaxed),
            0,
            "{algorithm}, initial exchange {initial_exchange}: allocations in 999 steps"
        );
        assert_eq!(system.tick(), 999);
    }
}

#[test]
fn one_system_per_worker_thread_shares_the_loaded_fmus() {
    let looped = description(&LOOP.replace("ALGORITHM", "gauss-seidel"));
    let fmus = std::sync::Arc::new(cosim::FmuSet::load(&looped).unwrap());
    let workers: Vec<_> = [-1.0, -2.0, -4.0]
        .into_iter()
        .map(|k| {
            let (mut looped, fmus) = (looped.clone(), fmus.clone());
            std::thread::spawn(move || {
                looped.fmus[0]
                    .parameters
                    .insert("k".into(), cosim::system_description::Value::Number(k));
                let mut system = cosim::System::new(&looped, &fmus, cosim::Options::default()).unwrap();
                system.run(&mut []).unwrap();
                system.value("i.x").unwrap()
            })
        })
        .collect();
    let finals: Vec<f64> = workers.into_iter().map(|w| w.join().unwrap()).collect();
    // x' = k x decays faster for larger |k|; each worker ran its own instances.
    assert!(
        finals[0] > finals[1] && finals[1] > finals[2] && finals[2] > 0.0,
        "{finals:?}"
    );
    let (single, _) = run(&LOOP.replace("ALGORITHM", "gauss-seidel"));
    assert_eq!(single.value("i.x"), Some(finals[0]));
}
