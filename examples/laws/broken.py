#!/usr/bin/env python3
"""Deliberately broken external laws, for descent's tests: the paper's law until period N
(default 10), then a fault of the kind given as the first argument:

  dies      exits without a word        hangs     stops answering
  nan       answers NaN                 garbage   prints a line that is not JSON
  wrong-seq answers the wrong period     long      prints a 100 MB line
  old       says hello in another protocol version (at the hello)
  changed   answers a slightly different demand (replay --verify-law finds it)
"""
import json
import math
import sys
import time

kind = sys.argv[1]
at = int(sys.argv[2]) if len(sys.argv) > 2 else 10


def send(text):
    sys.stdout.write(text + "\n")
    sys.stdout.flush()


k_alpha = k_omega = None
for line in sys.stdin:
    message = json.loads(line)
    if message["type"] == "hello":
        p = message["parameters"]
        k_alpha = math.sqrt(p["a_alpha"] / p["b_alpha"])
        k_omega = math.sqrt(p["a_omega"] / p["b_omega"])
        protocol = "descent-law/0" if kind == "old" else "descent-law/1"
        send(json.dumps({"type": "hello", "protocol": protocol, "name": "broken-" + kind, "version": "1"}))
    elif message["type"] == "reset":
        send(json.dumps({"type": "ready"}))
    elif message["type"] == "step":
        seq = message["seq"]
        x = message["state"]
        u_omega, u_alpha = -k_omega * x["omega_x_rad_s"], -k_alpha * x["alpha_rad"]
        if seq >= at:
            if kind == "dies":
                sys.exit(3)
            if kind == "hangs":
                time.sleep(3600)
            if kind == "nan":
                u_alpha = float("nan")
            if kind == "garbage":
                send("this is not json")
                continue
            if kind == "wrong-seq":
                seq += 1
            if kind == "long":
                sys.stdout.write("x" * 100_000_000 + "\n")
                sys.stdout.flush()
                continue
            if kind == "changed":
                u_alpha *= 1.000001
        send(json.dumps({"type": "demand", "seq": seq, "u_omega": u_omega, "u_alpha": u_alpha}))
    elif message["type"] == "end":
        send(json.dumps({"type": "bye"}))
