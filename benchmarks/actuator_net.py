"""Environment step rate on the actuator network (actuator=net) against the ideal PD (pd).

Both run the same batched environment (N instances over W worker processes, the paper's
randomisation and constraints) driven by the standing targets; rounds alternate pd and net and
the medians are reported, with their ratio (the network's cost shows as net/pd < 1). The network
is ``--net`` if given, else a small one fitted first with ``gcpo fit-actuator debug=smoke`` in a
temporary directory: the step cost depends on the architecture, which is the default one.
Prints one JSON line.
"""

from __future__ import annotations

import json
import statistics
import subprocess
import sys
import tempfile
from pathlib import Path

from env_throughput import env_rate, parser_with_run_args, setting


def fitted_network(tmp: Path) -> Path:
    subprocess.run(
        [
            sys.executable,
            "-m",
            "gcpo_cli",
            "fit-actuator",
            "debug=smoke",
            "fit_actuator.name=bench",
        ],
        cwd=tmp,
        check=True,
        capture_output=True,
    )
    return tmp / "data" / "actuator" / "bench.pt"


def main() -> None:
    parser = parser_with_run_args(__doc__)
    parser.add_argument("--net", type=Path, default=None, help="a fitted network (.pt)")
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        net = args.net.resolve() if args.net else fitted_network(Path(tmp))
        pd, nn = [], []
        for _ in range(args.rounds):
            size = (args.num_envs, args.workers, args.steps)
            pd.append(env_rate(*size, extra=("actuator=pd",)))
            nn.append(env_rate(*size, extra=("actuator=net", f"actuator.path={net}")))
    result = {
        "benchmark": "actuator_net",
        "pd_env_steps_per_s": round(statistics.median(pd), 1),
        "net_env_steps_per_s": round(statistics.median(nn), 1),
        "ratio_net_to_pd": round(statistics.median(n / p for n, p in zip(nn, pd, strict=True)), 3),
        **setting(args),
    }
    print(json.dumps(result))


if __name__ == "__main__":
    main()
