#!/usr/bin/env python3
"""The Python package's side of the benchmark suite (`cargo xtask bench`, the `python`
part; docs/performance.md): one measurement per call, one JSON object on stdout.

    bench_python.py run --stop S         cosim.run() of the robot: CPU seconds (every thread)
    bench_python.py steps --stop S       cosim.System.step() once per step from Python, and
                                         the same system stepped in one call (native)
    bench_python.py sweep STUDY [--shard I/N] [--jobs J]
                                         cosim.sweep(): wall seconds and runs
    bench_python.py import               seconds to `import cosim` in this fresh interpreter
    bench_python.py gym --steps N        cosim.gym: env.step() per second (through
                                         gymnasium.make and unwrapped, CPU time), the
                                         vector env of 64 robots (robot-steps per wall
                                         second), and CartPole-v1 through gymnasium.make

Each needs the package installed in this interpreter (`pip install ./python`)."""

import argparse
import json
import time


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("what", choices=["run", "steps", "sweep", "import", "gym"])
    parser.add_argument("study", nargs="?")
    parser.add_argument("--stop", type=float, default=10.0)
    parser.add_argument("--shard")
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--steps", type=int, default=100_000)
    args = parser.parse_args()
    if args.what == "import":
        started = time.perf_counter()
        import cosim  # noqa: F401

        print(json.dumps({"seconds": time.perf_counter() - started}))
        return
    import cosim

    if args.what == "gym":
        print(json.dumps(gym_rates(args.steps)))
        return
    if args.what == "run":
        started = time.process_time()
        result = cosim.run(stop_time=args.stop)
        print(json.dumps({"seconds": time.process_time() - started, "rows": result.rows}))
    elif args.what == "steps":
        def stepped(one_call):
            system = cosim.System(stop_time=args.stop)
            system.initialize()
            started = time.process_time()
            if one_call:
                system.step(10**12)
            else:
                while system.step():
                    pass
            seconds = time.process_time() - started
            system.terminate()
            return seconds

        print(json.dumps({"seconds": stepped(False), "native": stepped(True)}))
    else:
        import pandas  # noqa: F401 (the frame's import is no part of the study: a notebook has it)

        started = time.perf_counter()
        frame = cosim.sweep(args.study, jobs=args.jobs, shard=args.shard, progress=False)
        print(json.dumps({"seconds": time.perf_counter() - started, "runs": len(frame)}))


def stepped(env, action, steps, clock=time.process_time):
    """env.step(action) per second over `steps` steps, resets (when an episode ends) included."""
    env.reset(seed=0)
    started = clock()
    for _ in range(steps):
        if any(env.step(action)[2:4]):
            env.reset()
    return steps / (clock() - started)


def gym_rates(steps):
    import gymnasium
    import numpy
    import cosim.gym

    made = gymnasium.make("BalancingRobot-v0")
    vector = cosim.gym.BalancingRobotVectorEnv(64)
    vector.reset(seed=0)
    actions = numpy.full(64, 127)
    started = time.perf_counter()
    for _ in range(steps // 64):
        vector.step(actions)
    # Taken here: the dict below runs the single envs first, which must not count.
    vector_rate = (steps // 64) * 64 / (time.perf_counter() - started)
    return {
        "single": stepped(made, 127, steps),
        "unwrapped": stepped(made.unwrapped, 127, steps),
        "vector": vector_rate,
        "cartpole": stepped(gymnasium.make("CartPole-v1"), 1, steps),
    }


if __name__ == "__main__":
    main()
