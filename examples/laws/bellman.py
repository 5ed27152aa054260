#!/usr/bin/env python3
"""The paper's Bellman law as an external law of descent (protocol descent-law/1).

u_omega = -sqrt(a_omega/b_omega)*omega_x, u_alpha = -sqrt(a_alpha/b_alpha)*alpha, written in
the order the built-in law computes them, so the flight is the built-in law's to the bit.
Standard library only:  descent sim bakry2022 --law-exec "python3 examples/laws/bellman.py"
"""
import json
import math
import sys


def send(message):
    sys.stdout.write(json.dumps(message) + "\n")
    sys.stdout.flush()


def main():
    k_alpha = k_omega = None
    for line in sys.stdin:
        message = json.loads(line)
        kind = message["type"]
        if kind == "hello":
            p = message["parameters"]
            k_alpha = math.sqrt(p["a_alpha"] / p["b_alpha"])
            k_omega = math.sqrt(p["a_omega"] / p["b_omega"])
            send({"type": "hello", "name": "bellman.py", "version": "1", "log": ["u_alpha"]})
        elif kind == "reset":
            send({"type": "ready"})  # the law has no memory to forget
        elif kind == "step":
            x = message["state"]
            u_omega = -k_omega * x["omega_x_rad_s"]
            u_alpha = -k_alpha * x["alpha_rad"]
            send({"type": "demand", "seq": message["seq"], "u_omega": u_omega, "u_alpha": u_alpha,
                  "log": {"u_alpha": u_alpha}})
        elif kind == "end":
            send({"type": "bye"})
    # descent closed our input: the flight is over.


if __name__ == "__main__":
    main()
