#!/usr/bin/python3
"""Cross-compiles the base firmware for a Cortex-M4F, links it bare-metal, checks it and reports
its size.

  cross_build.py OUT_DIR [--markdown]

Compiles firmware_bridge/firmware/*.c with Debian's arm-none-eabi-gcc
(-mcpu=cortex-m4 -mfpu=fpv4-sp-d16 -mfloat-abi=hard -mthumb -std=c99 -ffreestanding -Os
-Wall -Wextra -Werror, plus -Wpedantic -Wconversion), links them with board_stub.c under
-nostdlib (the link fails on any undefined symbol) and fails unless:
  - the firmware objects reference nothing outside themselves but string.h functions;
  - the image references no malloc/free/printf family symbol;
  - the firmware objects hold no floating-point instruction (the command path is integer);
  - the firmware's call graph has no cycle (no recursion);
  - flash (text + data) <= 16 KiB and RAM (data + bss + worst-case stack) <= 4 KiB.
Prints the sizes (flash = text + data, RAM = data + bss) of the firmware objects and of the
linked image, the firmware state's size and the worst-case stack depth. Exit 0 only if every
check holds; a missing compiler fails (scripts/install-deps installs gcc-arm-none-eabi).
"""
import os
import re
import shutil
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
FW_DIR = os.path.dirname(HERE)
SOURCES = ["swath_fw_proto.c", "swath_fw_base.c"]
CFLAGS = ["-mcpu=cortex-m4", "-mfpu=fpv4-sp-d16", "-mfloat-abi=hard", "-mthumb", "-std=c99",
          "-ffreestanding", "-Os", "-Wall", "-Wextra", "-Werror", "-Wpedantic", "-Wconversion",
          "-ffunction-sections", "-fdata-sections", "-fstack-usage", "-fcallgraph-info=su"]
STRING_H = {"memcpy", "memset", "memmove", "memcmp", "strlen"}
FORBIDDEN = re.compile(r"^(malloc|free|calloc|realloc|_sbrk|sbrk|printf|sprintf|snprintf|vprintf|"
                       r"vsnprintf|fprintf|puts|putchar|_printf_float|_?_?aeabi_[dfl]\w*|exit|abort)$")
# VFP/FPU mnemonics in Thumb-2 disassembly.
FLOAT_INSN = re.compile(r"\tv(add|sub|mul|div|mla|mls|nmul|neg|abs|sqrt|cvt|cmp|mov|ldr|str|push|pop|"
                        r"ldm|stm|fma|fms)\S*\s")
FLASH_BUDGET = 16 * 1024
RAM_BUDGET = 4 * 1024


def fail(msg):
    print("cross_build: " + msg, file=sys.stderr)
    sys.exit(1)


def tool(name):
    path = shutil.which(name)
    if not path:
        fail(f"{name} not found (scripts/install-deps installs gcc-arm-none-eabi)")
    return path


def run(cmd):
    r = subprocess.run(cmd, capture_output=True, text=True)
    if r.returncode != 0:
        fail("command failed: " + " ".join(cmd) + "\n" + r.stdout + r.stderr)
    return r.stdout


def sizes(size_tool, files):
    """(text, data, bss) summed over files, from arm-none-eabi-size (Berkeley format)."""
    out = run([size_tool, "-B"] + files)
    text = data = bss = 0
    for line in out.splitlines()[1:]:
        f = line.split()
        text, data, bss = text + int(f[0]), data + int(f[1]), bss + int(f[2])
    return text, data, bss


def call_graph(ci_files):
    """Functions -> (own stack bytes, callees) from GCC's -fcallgraph-info=su files."""
    nodes, edges = {}, {}
    for path in ci_files:
        with open(path) as f:
            for line in f:
                m = re.match(r'node: \{ title: "([^"]+)" label: "[^\\]*\\n[^\\]*\\n(\d+) bytes', line)
                if m:
                    nodes[m.group(1)] = int(m.group(2))
                    continue
                m = re.match(r'edge: \{ sourcename: "([^"]+)" targetname: "([^"]+)"', line)
                if m:
                    edges.setdefault(m.group(1), set()).add(m.group(2))
    return nodes, edges


def short(name):
    return name.rsplit(":", 1)[-1]


def check_acyclic_and_depth(nodes, edges):
    """Fails on a cycle; returns the deepest stack (bytes) from any function and its chain.
    Iterative DFS (the checker itself keeps to the rule it checks)."""
    depth, chain = {}, {}
    for root in nodes:
        if root in depth:
            continue
        stack = [(root, iter(sorted(edges.get(root, ()))))]
        on_path = {root}
        while stack:
            fn, it = stack[-1]
            nxt = next(it, None)
            if nxt is None:
                stack.pop()
                on_path.discard(fn)
                best, best_chain = 0, []
                for c in edges.get(fn, ()):
                    if c in depth and depth[c] > best:
                        best, best_chain = depth[c], chain[c]
                depth[fn] = nodes.get(fn, 0) + best
                chain[fn] = [short(fn)] + best_chain
                continue
            if nxt in on_path:
                fail("recursion: " + " -> ".join(short(f) for f, _ in stack) + " -> " + short(nxt))
            if nxt in depth or nxt not in nodes:
                if nxt not in nodes:  # hooks (indirect calls) and string.h: the board's frames
                    depth.setdefault(nxt, 0)
                    chain.setdefault(nxt, [short(nxt)])
                continue
            on_path.add(nxt)
            stack.append((nxt, iter(sorted(edges.get(nxt, ())))))
    entry = max(("swath_fw_poll", "swath_fw_init", "swath_fw_inputs_changed"), key=lambda e: depth.get(e, 0))
    return depth.get(entry, 0), chain.get(entry, [])


def build(out_dir):
    gcc, size_tool, nm = tool("arm-none-eabi-gcc"), tool("arm-none-eabi-size"), tool("arm-none-eabi-nm")
    objdump = tool("arm-none-eabi-objdump")
    os.makedirs(out_dir, exist_ok=True)
    fw_objs = []
    for src in SOURCES:
        obj = os.path.join(out_dir, src[:-2] + ".o")
        run([gcc] + CFLAGS + ["-c", os.path.join(FW_DIR, src), "-o", obj])
        fw_objs.append(obj)
    stub_obj = os.path.join(out_dir, "board_stub.o")
    # The stub's own memcpy/memset loops must not be turned back into calls to themselves.
    run([gcc] + CFLAGS + ["-fno-tree-loop-distribute-patterns", "-c", os.path.join(HERE, "board_stub.c"),
                          "-o", stub_obj])
    elf = os.path.join(out_dir, "swath_base_fw.elf")
    run([gcc] + CFLAGS[:6] + ["-nostdlib", "-nostartfiles", "-T", os.path.join(HERE, "cortex_m4.ld"),
                              "-Wl,--gc-sections", "-Wl,--no-undefined", "-Wl,-Map=" + elf[:-4] + ".map",
                              "-o", elf] + fw_objs + [stub_obj])
    return gcc, size_tool, nm, objdump, fw_objs, elf


def check(nm, objdump, fw_objs, elf):
    own = set()
    undefined = set()
    for obj in fw_objs:
        for line in run([nm, obj]).splitlines():
            f = line.split()
            if len(f) == 3 and f[1] in "TtDdBbRr":
                own.add(f[2])
            elif len(f) == 2 and f[0] == "U":
                undefined.add(f[1])
    outside = sorted(undefined - own - STRING_H)
    if outside:
        fail("the firmware references symbols outside itself and string.h: " + ", ".join(outside))
    image_syms = {line.split()[-1] for line in run([nm, elf]).splitlines() if line.split()}
    bad = sorted(s for s in image_syms if FORBIDDEN.match(s))
    if bad:
        fail("the image references C library symbols it must not: " + ", ".join(bad))
    for obj in fw_objs:
        m = FLOAT_INSN.search(run([objdump, "-d", obj]))
        if m:
            fail(f"{os.path.basename(obj)} holds a floating-point instruction ({m.group(0).strip()})")
    return sorted(undefined - own)


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    if len(args) != 1:
        fail("usage: cross_build.py OUT_DIR [--markdown]")
    out_dir = args[0]
    gcc, size_tool, nm, objdump, fw_objs, elf = build(out_dir)
    libc_used = check(nm, objdump, fw_objs, elf)
    nodes, edges = call_graph([o[:-2] + ".ci" for o in fw_objs])
    stack_bytes, stack_chain = check_acyclic_and_depth(nodes, edges)
    ft, fd, fb = sizes(size_tool, fw_objs)
    it, idata, ib = sizes(size_tool, [elf])
    state = 0
    for line in run([nm, "-S", elf]).splitlines():
        f = line.split()
        if len(f) == 4 and f[3] == "firmware":
            state = int(f[1], 16)
    flash = it + idata
    ram = idata + ib + stack_bytes
    version = run([gcc, "--version"]).splitlines()[0]
    if "--markdown" in sys.argv:
        print("| part | flash (text + data) | RAM (data + bss) |")
        print("|---|---|---|")
        print(f"| firmware objects ({', '.join(SOURCES)}) | {ft + fd} B | {fd + fb} B |")
        print(f"| linked image (firmware + board stub, --gc-sections) | {flash} B | {idata + ib} B |")
        print(f"| firmware state (`swath_fw_base`, in the image's bss) | — | {state} B |")
        print(f"| worst-case stack from `swath_fw_poll` (hooks' own frames excluded) | — | {stack_bytes} B |")
        print(f"| budget | {FLASH_BUDGET} B | {RAM_BUDGET} B (data + bss + stack: {ram} B) |")
    else:
        print(f"compiler: {version}")
        print(f"firmware objects: text {ft} data {fd} bss {fb} -> flash {ft + fd} B, RAM {fd + fb} B")
        print(f"linked image:     text {it} data {idata} bss {ib} -> flash {flash} B, RAM {idata + ib} B")
        print(f"firmware state (swath_fw_base): {state} B; worst-case stack {stack_bytes} B "
              f"({' -> '.join(stack_chain)})")
        print(f"string.h functions used: {', '.join(libc_used) or 'none'}")
        print(f"budget: flash {flash} / {FLASH_BUDGET} B, RAM (data + bss + stack) {ram} / {RAM_BUDGET} B")
    if flash > FLASH_BUDGET:
        fail(f"flash {flash} B over the budget of {FLASH_BUDGET} B")
    if ram > RAM_BUDGET:
        fail(f"RAM {ram} B (data + bss + stack) over the budget of {RAM_BUDGET} B")


if __name__ == "__main__":
    main()
