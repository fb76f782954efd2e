"""The reward's terms per step, standing vs trotting (the README's reward table).

For each forward command, the same environment (randomisation off, penalties at full weight
k_c = 1, the drives the policy trains on) runs once with the joints held at the nominal stance
and once with the trot controller; every reward term is averaged over the steps after the first
``--settle`` seconds. Prints one JSON line; ``--markdown`` prints the table as well.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
from pathlib import Path

from gcpo_cli.evaluate.reward_table import per_term
from gcpo_cli.hydra_app import resolved
from gcpo_cli.hydra_configs import compose

COMMANDS = (0.25, 0.5, 0.8)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    default_net = "pretrained/anydrive.pt" if Path("pretrained/anydrive.pt").exists() else None
    parser.add_argument("--net", default=default_net, help="actuator network (.pt)")
    parser.add_argument("--seconds", type=float, default=6.0)
    parser.add_argument("--settle", type=float, default=2.0)
    parser.add_argument("--markdown", action="store_true")
    args = parser.parse_args()
    overrides = ["actuator=net", f"actuator.path={args.net}"] if args.net else ["actuator=sea"]
    plain = resolved(compose("gen_reference", overrides))
    table = {
        f"{agent} @ {v:g} m/s": per_term(plain, agent, (v, 0.0, 0.0), args.seconds, args.settle)
        for v in COMMANDS
        for agent in ("stand", "trot")
    }
    line = {
        "benchmark": "reward_terms",
        "actuator": overrides,
        "per_step": table,
        "machine": f"{platform.machine()} {os.cpu_count()} cores, {platform.python_version()}",
    }
    print(json.dumps(line))
    if args.markdown:
        terms = [k for k in next(iter(table.values())) if k not in ("total", "falls")]
        print("| term | " + " | ".join(table) + " |")
        print("|---|" + "---|" * len(table))
        for term in [*terms, "total"]:
            cells = [f"{row[term]:+.3f}" for row in table.values()]
            print(f"| {'**total**' if term == 'total' else term} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
