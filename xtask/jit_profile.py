#!/usr/bin/env python3
"""Where lavapipe's JIT-compiled shaders spend their time (docs/perf.md, first section).

Runs a command (a `strata render` long enough to outlast the sampling), copies the process's
anonymous executable mappings (lavapipe's compiled pipelines) out of /proc/PID/mem once they are
compiled, samples the process with `perf record -p`, then disassembles the copies with objdump
and puts the samples on instructions. Prints each compiled function's share of the samples, and
the share in loops over the eight lanes (storage-buffer loads and stores, atomics), which is where
lavapipe does memory work lane by lane. Needs perf, objdump and the right to read the process's
memory (root, or ptrace permission).

    python3 xtask/jit_profile.py [--warmup S] [--seconds S] [--annotated FILE] [--loops] -- COMMAND...
"""

import argparse
import collections
import os
import re
import signal
import subprocess
import sys
import tempfile
import time


def copy_jit_code(pid, folder):
    """The anonymous executable mappings of `pid`, each written to a file: [(start, path)]."""
    regions = []
    with open(f"/proc/{pid}/maps") as maps, open(f"/proc/{pid}/mem", "rb") as mem:
        for line in maps:
            fields = line.split()
            if "x" not in fields[1] or len(fields) > 5:
                continue
            start, end = (int(x, 16) for x in fields[0].split("-"))
            mem.seek(start)
            path = os.path.join(folder, f"jit_{start:x}.bin")
            with open(path, "wb") as out:
                out.write(mem.read(end - start))
            regions.append((start, path))
    return regions


def disassemble(regions, samples):
    """[(samples, address, instruction)] over every region, in address order."""
    instructions = []
    for start, path in sorted(regions):
        text = subprocess.run(["objdump", "-D", "-b", "binary", "-mi386:x86-64", f"--adjust-vma={start:#x}", path],
                              capture_output=True, text=True, check=True).stdout
        for line in text.splitlines():
            m = re.match(r"\s*([0-9a-f]+):\s+(?:[0-9a-f]{2} )+\s*(.*)$", line)
            if m:
                address = int(m.group(1), 16)
                instructions.append((samples.get(address, 0), address, m.group(2).strip()))
    return instructions


# A lane's scalar load of a word into its slot of the vector, and a lane's scalar store.
LOAD = re.compile(r"vpbroadcastd \(%r\w+,%r\w+,4\)")
STORE = re.compile(r"mov\s+%\w+,\(%r\w+(,%r\w+,?\d?)?\)")


def lane_loops(instructions, first, last):
    """Index ranges of the loops over eight lanes in first..last: a backward jump to a counter
    compared with 8 (how lavapipe loops over lanes), classified by what the body does."""
    at = {a: i for i, (_, a, _) in enumerate(instructions)}
    loops = []
    for i in range(first, last + 1):
        m = re.match(r"jmp\s+0x([0-9a-f]+)", instructions[i][2])
        if not m:
            continue
        target = at.get(int(m.group(1), 16))
        if target is None or not first <= target < i or i - target > 80:
            continue
        head = " ".join(instructions[k][2] for k in range(target, min(target + 4, last + 1)))
        if not re.search(r"cmp\s+\$0x8,", head):
            continue
        body = " | ".join(instructions[k][2] for k in range(target, i + 1))
        if "lock" in body:
            kind = "atomic"
        elif LOAD.search(body):
            kind = "load"
        elif STORE.search(body):
            kind = "store"
        else:
            kind = "other"
        loops.append((target, i, kind))
    return loops


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--warmup", type=float, default=3.0, help="seconds before copying the code (pipelines compiled)")
    parser.add_argument("--seconds", type=float, default=3.0, help="seconds of sampling")
    parser.add_argument("--annotated", help="write the disassembly, each instruction with its samples, here")
    parser.add_argument("--loops", action="store_true",
                        help="list each function's lane loops: kind, words loaded or stored per lane, length, share")
    parser.add_argument("command", nargs=argparse.REMAINDER)
    args = parser.parse_args()
    command = args.command[1:] if args.command[:1] == ["--"] else args.command
    if not command:
        parser.error("no command to profile")
    with tempfile.TemporaryDirectory() as folder:
        process = subprocess.Popen(command, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        try:
            time.sleep(args.warmup)
            if process.poll() is not None:
                sys.exit(f"{command[0]} ended within the warm-up: give it more work")
            regions = copy_jit_code(process.pid, folder)
            data = os.path.join(folder, "perf.data")
            subprocess.run(["perf", "record", "-q", "-F", "2000", "-p", str(process.pid), "-o", data, "--", "sleep", str(args.seconds)],
                           check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        finally:
            process.send_signal(signal.SIGKILL)
            process.wait()
        script = subprocess.run(["perf", "script", "-i", data, "-F", "ip"], capture_output=True, text=True, check=True).stdout
        samples = collections.Counter(int(line, 16) for line in script.split())
        instructions = disassemble(regions, samples)
    total = sum(samples.values())
    jit = sum(c for c, _, _ in instructions)
    print(f"{total} samples, {jit / max(total, 1):.1%} in JIT code")
    start = 0
    for end, (_, _, text) in enumerate(instructions):
        if not text.startswith("ret"):
            continue
        share = sum(instructions[k][0] for k in range(start, end + 1))
        if share >= 0.01 * total:
            kinds = collections.Counter()
            for first, last, kind in lane_loops(instructions, start, end):
                kinds[kind] += sum(instructions[k][0] for k in range(first, last + 1))
            loops = ", ".join(f"{kind} {n / share:.0%}" for kind, n in kinds.most_common())
            print(f"function at {instructions[start][1]:#x} ({end - start + 1} instructions): {share / total:.1%} of the samples; "
                  f"in lane loops: {loops or 'none'}")
            if args.loops:
                for first, last, kind in lane_loops(instructions, start, end):
                    body = [instructions[k][2] for k in range(first, last + 1)]
                    loaded = sum(1 for text in body if LOAD.search(text))
                    stored = sum(1 for text in body if STORE.search(text))
                    n = sum(instructions[k][0] for k in range(first, last + 1))
                    print(f"    {kind:6} loop at {instructions[first][1]:#x}: {loaded} words loaded, {stored} stored a lane, "
                          f"{last - first + 1} instructions, {n / share:.1%} of the function")
        start = end + 1
    if args.annotated:
        with open(args.annotated, "w") as out:
            for count, address, text in instructions:
                out.write(f"{count:6d} {address:x}: {text}\n")


if __name__ == "__main__":
    main()
