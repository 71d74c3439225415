//! docs/estimators.md holds the tables that `scripts/estimator_comparison.py` computes from
//! the packed FMUs now (about ten seconds of closed-loop runs in `cosim`).

use packed_fmu_tests::cross_tool::check_script;

#[test]
fn the_documented_estimator_comparison_is_what_the_fmus_give() {
    check_script(
        "estimator_comparison.py",
        "docs/estimators.md is out of date: run `.venv/bin/python scripts/estimator_comparison.py --write` and review the diff",
    );
}
