"""make bench: runs every benchmark module, collects its JSON lines, writes bench/results.json.

Each benchmark module prints lines `{"name": ..., "value": ..., "unit": ...}` on stdout; this
runner adds the module and the machine and writes them all to one file.
"""
import argparse
import datetime
import json
import os
import platform
import subprocess
import sys

BENCHMARKS = [
    'push_perception.bench',
    'push_perception.bench_rgbd',
    'push_ur.bench',
    'push_sim.bench',
    'push_sim.bench_datagen',
    'push_sim.bench_rgbd',
    'push_planner.bench.bench_models',
    'push_planner.bench.bench_planner',
    'push_planner.bench.bench_decision_parts',
    'push_planner.bench.bench_eval',
    'push_planner.bench.bench_symmetry',
    'push_planner.bench.bench_symmetry_gap',
    'push_planner.bench.bench_pcom_fit',
    'push_planner.bench.bench_vcom',
    'push_planner.bench.bench_fde_shapes',
    'push_planner.view.bench_view',
    'push_planner.bench.bench_idle_graph',
]


def machine() -> dict:
    import torch
    cpu = platform.processor() or platform.machine()
    try:
        with open('/proc/cpuinfo') as f:
            cpu = next(line.split(':', 1)[1].strip() for line in f if line.startswith('model name'))
    except (OSError, StopIteration):
        pass
    return {'cpu': cpu, 'cores': os.cpu_count(), 'python': platform.python_version(),
            'torch': torch.__version__, 'platform': platform.platform()}


def run(module: str, timeout: float) -> tuple[list[dict], str]:
    try:
        proc = subprocess.run([sys.executable, '-m', module], capture_output=True, text=True,
                              timeout=timeout)
    except subprocess.TimeoutExpired:
        return [], f'timed out after {timeout:.0f} s'
    rows = []
    for line in proc.stdout.splitlines():
        if line.startswith('{'):
            row = json.loads(line)
            rows.append({**row, 'benchmark': module})
    error = '' if proc.returncode == 0 else proc.stderr.strip().splitlines()[-1:]
    return rows, ' '.join(error) if error else ''


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument('--out', default='bench/results.json')
    parser.add_argument('--only', nargs='*', help='run only these modules')
    parser.add_argument('--timeout', type=float, default=1800.0, help='per module (s)')
    args = parser.parse_args()
    results, failures = [], {}
    for module in args.only or BENCHMARKS:
        print(f'[bench] {module}', flush=True)
        rows, error = run(module, args.timeout)
        for row in rows:
            print(f"  {row['name']}: {row['value']:.4g} {row['unit']}")
        results.extend(rows)
        if error:
            failures[module] = error
            print(f'  FAILED: {error}')
    report = {'machine': machine(), 'date': datetime.datetime.now().isoformat(timespec='seconds'),
              'results': results, 'failures': failures}
    os.makedirs(os.path.dirname(args.out) or '.', exist_ok=True)
    with open(args.out, 'w') as f:
        json.dump(report, f, indent=2)
    print(f'[bench] wrote {len(results)} figures to {args.out}')
    return 1 if failures else 0


if __name__ == '__main__':
    sys.exit(main())
