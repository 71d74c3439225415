//! `emergency::install` in a process of its own (it sets signal handlers and starts the
//! monitor thread): a second call installs nothing more.

/// The threads of this process.
fn threads() -> usize {
    std::fs::read_dir("/proc/self/task").unwrap().count()
}

#[test]
fn the_emergency_paths_are_installed_once() {
    let before = threads();
    assert!(cosim::emergency::install(None), "the first call installs");
    assert_eq!(threads(), before + 1, "the monitor thread");
    for _ in 0..3 {
        assert!(!cosim::emergency::install(None), "a later call installs nothing");
    }
    assert_eq!(threads(), before + 1, "no second monitor thread");
}
