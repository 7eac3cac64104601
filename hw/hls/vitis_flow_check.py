#!/usr/bin/env python3
# Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
"""What can be checked of the Vitis HLS flow (hw/hls/run_hls.tcl) with g++ only.

  python3 hw/hls/vitis_flow_check.py [--root DIR] [--build DIR] [--junit FILE]

Checks, each a JUnit test case:

  tcl_file_set     hw/hls/run_hls.tcl is run by tclsh with the Vitis commands
                   stubbed: the kernel files (add_files), the testbench files
                   (add_files -tb), their -cflags and the csim / cosim -argv are
                   the ones the Tcl itself computes (no second list here).
  csim_build       those files compiled with exactly those flags and linked,
  csim_run         run with csim_design's -argv, as csim_design does.
  cosim_build_D    for DATAPATH=D (float, fixed): the kernel as synthesized
  cosim_run_D      (FDM_SYNTHESIZED_CORE=1: one datapath and the identification
                   the synthesized core writes), called through a wrapper that
                   copies each m_axi pointer's pragma-declared depth in and
                   out, as co-simulation's wrapper does, under AddressSanitizer
                   (a testbench buffer shorter than its depth is an error);
                   run with cosim_design's -argv.
  maxi_width       every m_axi port's data width (the pointee's size; Vitis
                   aggregates a struct to its whole size) <= 1024 bits, the
                   AXI4 maximum; every pointer argument of the top has an m_axi
                   pragma with a depth.
  dataflow_channels  in the DATAFLOW region every hls::stream has one writer
                   and one reader process, and every variable passed by
                   reference or pointer (arrays, structs, memory ports) at most
                   one reader and one writer; by-value scalars may fan out.

Exit status 0 when every case passes. Needs tclsh and g++ (CXX), nothing of
Vitis. The compile commands use only the Tcl's flags, plus -O1 (an
optimization level, as csim_design -O / cosim_design -O; the IEEE single
precision arithmetic is unchanged: -ffp-contract=off is in the Tcl's flags)
and, for the co-simulation stand-in, -fsanitize=address.
"""

import argparse
import os
import re
import shlex
import subprocess
import sys
import time
from xml.sax.saxutils import escape, quoteattr

TCL_STUBS = r"""
proc fdm_argv_of {args} {
  set i [lsearch -exact $args -argv]
  if {$i < 0} { return "" }
  return [lindex $args [expr {$i + 1}]]
}
proc open_project {args} {}
proc set_top {name} { puts "TOP\t$name" }
proc add_files {args} {
  set tb 0
  set cflags ""
  set files {}
  for {set i 0} {$i < [llength $args]} {incr i} {
    set a [lindex $args $i]
    if {$a eq "-tb"} {
      set tb 1
    } elseif {$a eq "-cflags" || $a eq "-csimflags"} {
      incr i
      if {$a eq "-cflags"} { set cflags [lindex $args $i] }
    } else {
      lappend files $a
    }
  }
  foreach f $files { puts "FILE\t$tb\t$f\t$cflags" }
}
proc open_solution {args} {}
proc set_part {args} {}
proc create_clock {args} {}
proc config_interface {args} {}
proc config_dataflow {args} {}
proc csim_design {args} { puts "CSIM\t[fdm_argv_of {*}$args]" }
proc csynth_design {args} {}
proc cosim_design {args} { puts "COSIM\t[fdm_argv_of {*}$args]" }
proc export_design {args} {}
rename exit fdm_real_exit
proc exit {args} { fdm_real_exit 0 }
"""


class Case:
    def __init__(self, name):
        self.name = name
        self.ok = True
        self.log = []
        self.seconds = 0.0

    def fail(self, msg):
        self.ok = False
        self.log.append("FAIL: " + msg)

    def note(self, msg):
        self.log.append(msg)


def run(cmd, cwd=None, env=None, timeout=3000):
    p = subprocess.run(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True, timeout=timeout)
    return p.returncode, p.stdout


def tcl_flow(root, env_overrides):
    """The file set, flags and argv run_hls.tcl gives under env_overrides."""
    tcl = os.path.join(root, "hw", "hls", "run_hls.tcl")
    env = dict(os.environ)
    for k in ("CSIM", "CSYNTH", "COSIM", "EXPORT", "DATAPATH", "MAX_SIZE", "BOUNDARY_DEPTH",
              "LOCAL_DEPTH", "FIFO_STORAGE"):
        env.pop(k, None)
    env.update(env_overrides)
    script = TCL_STUBS + "\nsource {%s}\n" % tcl
    p = subprocess.run(["tclsh"], input=script, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                       universal_newlines=True, env=env)
    flow = {"top": None, "kernel": [], "tb": [], "csim": None, "cosim": None, "raw": p.stdout}
    if p.returncode != 0:
        raise RuntimeError("tclsh failed on %s:\n%s" % (tcl, p.stdout))
    for line in p.stdout.splitlines():
        parts = line.split("\t")
        if parts[0] == "TOP":
            flow["top"] = parts[1]
        elif parts[0] == "FILE":
            entry = (parts[2], shlex.split(parts[3]))
            flow["tb" if parts[1] == "1" else "kernel"].append(entry)
        elif parts[0] == "CSIM":
            flow["csim"] = shlex.split(parts[1])
        elif parts[0] == "COSIM":
            flow["cosim"] = shlex.split(parts[1])
    return flow


def cxx():
    return shlex.split(os.environ.get("CXX", "g++"))


def compile_and_link(case, flow, outdir, extra_kernel, extra_tb, extra_link, extra_sources=()):
    os.makedirs(outdir, exist_ok=True)
    objs = []
    sources = [(f, fl + extra_kernel) for f, fl in flow["kernel"]] + list(extra_sources)
    sources += [(f, fl + extra_tb) for f, fl in flow["tb"]]
    for src, flags in sources:
        if not src.endswith((".cpp", ".cc", ".c")):
            continue  # data files of the testbench (the manifest)
        obj = os.path.join(outdir, os.path.basename(src) + ".o")
        cmd = cxx() + ["-c", src, "-o", obj] + flags + ["-O1"]
        rc, out = run(cmd)
        if rc != 0:
            case.fail("compile %s" % src)
            case.note(" ".join(cmd))
            case.note(out[-6000:])
            return None
        objs.append(obj)
    exe = os.path.join(outdir, "tb")
    cmd = cxx() + objs + ["-o", exe] + extra_link
    rc, out = run(cmd)
    if rc != 0:
        case.fail("link (the file set of run_hls.tcl)")
        case.note(" ".join(cmd))
        case.note(out[-6000:])
        return None
    case.note("built %s from %d files" % (exe, len(objs)))
    return exe


def run_tb(case, exe, argv, cwd, env=None):
    cmd = [exe] + argv
    rc, out = run(cmd, cwd=cwd, env=env)
    case.note("$ " + " ".join(cmd))
    case.note(out[-8000:])
    if rc != 0:
        case.fail("testbench exit status %d" % rc)


# ---- C++ source parsing (the kernel's own style: one declaration per call) ----

def strip_comments(s):
    s = re.sub(r"/\*.*?\*/", " ", s, flags=re.S)
    return re.sub(r"//[^\n]*", " ", s)


def matching(s, i, open_c, close_c):
    depth = 0
    for j in range(i, len(s)):
        if s[j] == open_c:
            depth += 1
        elif s[j] == close_c:
            depth -= 1
            if depth == 0:
                return j
    raise ValueError("unbalanced %s" % open_c)


def split_top(s):
    out, depth, cur = [], 0, ""
    for c in s:
        if c in "(<[{":
            depth += 1
        elif c in ")>]}":
            depth -= 1
        if c == "," and depth == 0:
            out.append(cur.strip())
            cur = ""
        else:
            cur += c
    if cur.strip():
        out.append(cur.strip())
    return out


def param_of(decl):
    """(type, name) of one parameter declaration."""
    decl = decl.split("=")[0].strip()
    m = re.match(r"(.*?)([A-Za-z_]\w*)\s*(\[[^\]]*\])*\s*$", decl, re.S)
    if not m:
        return decl, ""
    typ = m.group(1).strip() + ("[]" if m.group(3) else "")
    return re.sub(r"\s+", " ", typ), m.group(2)


def find_definition(sources, fn):
    """(params, body) of the definition of function fn in the given texts."""
    pat = re.compile(r"\bvoid\s+%s\s*\(" % re.escape(fn))
    for text in sources.values():
        for m in pat.finditer(text):
            lp = m.end() - 1
            rp = matching(text, lp, "(", ")")
            rest = text[rp + 1:].lstrip()
            if not rest.startswith("{"):
                continue  # a declaration
            b0 = text.index("{", rp)
            b1 = matching(text, b0, "{", "}")
            params = [param_of(d) for d in split_top(text[lp + 1:rp])]
            return params, text[b0:b1 + 1]
    return None, None


def resolve_int(token, sources):
    token = token.strip()
    if re.fullmatch(r"\d+", token):
        return int(token)
    for text in sources.values():
        m = re.search(r"#\s*define\s+%s\s+(\d+)\b" % re.escape(token), text)
        if m:
            return int(m.group(1))
    return None


def pragma_args(text, kind):
    """key=value dicts of FDM_HLS(INTERFACE m_axi ...) / #pragma HLS INTERFACE m_axi."""
    out = []
    for m in re.finditer(r"FDM_HLS\(\s*INTERFACE\s+%s\b([^\n]*)\)\s*$" % kind, text, re.M):
        out.append(m.group(1))
    for m in re.finditer(r"#\s*pragma\s+HLS\s+INTERFACE\s+%s\b([^\n]*)$" % kind, text, re.M):
        out.append(m.group(1))
    res = []
    for body in out:
        kv = dict(re.findall(r"(\w+)\s*=\s*([\w.]+)", body))
        res.append(kv)
    return res


def kernel_sources(flow):
    texts = {}
    dirs = set()
    for f, _ in flow["kernel"]:
        dirs.add(os.path.dirname(f))
        texts[f] = strip_comments(open(f).read())
    for d in dirs:
        for name in sorted(os.listdir(d)):
            p = os.path.join(d, name)
            if name.endswith((".h", ".inc")) and p not in texts:
                texts[p] = strip_comments(open(p).read())
    return texts


def top_signature(flow, sources):
    params, body = find_definition({f: t for f, t in sources.items() if f.endswith(".cpp")},
                                   flow["top"])
    if params is None:
        raise RuntimeError("no definition of the top function %s" % flow["top"])
    return params, body


def element_type(typ):
    t = typ.replace("const", " ").replace("*", " ").replace("&", " ").replace("[]", " ")
    return re.sub(r"\s+", " ", t).strip()


def maxi_ports(flow, sources):
    params, body = top_signature(flow, sources)
    pragmas = {kv.get("port"): kv for kv in pragma_args(body, "m_axi")}
    ports = []
    for typ, name in params:
        if "*" not in typ and "[]" not in typ:
            continue
        kv = pragmas.get(name)
        ports.append({"name": name, "type": typ, "elem": element_type(typ),
                      "const": typ.strip().startswith("const"),
                      "bundle": kv.get("bundle") if kv else None,
                      "depth_token": kv.get("depth") if kv else None,
                      "depth": resolve_int(kv["depth"], sources) if kv and "depth" in kv else None,
                      "has_pragma": kv is not None})
    return params, ports


def check_maxi(case, flow, sources, outdir):
    params, ports = maxi_ports(flow, sources)
    for p in ports:
        if not p["has_pragma"]:
            case.fail("pointer argument %s has no m_axi INTERFACE pragma" % p["name"])
        elif p["depth"] is None:
            case.fail("m_axi port %s: no depth (or depth %s not a literal / #define)" %
                      (p["name"], p["depth_token"]))
    if not case.ok:
        return
    top_file = [f for f, _ in flow["kernel"] if flow["top"] in open(f).read()]
    header = re.search(r'#include\s+"([^"]+)"', open(top_file[0]).read()).group(1)
    prog = os.path.join(outdir, "maxi_widths.cpp")
    os.makedirs(outdir, exist_ok=True)
    with open(prog, "w") as f:
        f.write('#include <cstdio>\n#include "%s"\nusing namespace fdm;\nint main() {\n' %
                os.path.join(os.path.dirname(top_file[0]), header))
        for p in ports:
            f.write('  std::printf("%%s %%zu\\n", "%s", sizeof(%s));\n' % (p["name"], p["elem"]))
        f.write("  return 0;\n}\n")
    exe = os.path.join(outdir, "maxi_widths")
    rc, out = run(cxx() + [prog, "-o", exe] + flow["kernel"][0][1])
    if rc != 0:
        case.fail("cannot compile the port-width probe")
        case.note(out[-4000:])
        return
    rc, out = run([exe])
    sizes = dict((l.split()[0], int(l.split()[1])) for l in out.splitlines() if l.strip())
    bundles = {}
    for p in ports:
        bits = 8 * sizes[p["name"]]
        width = 8
        while width < bits:
            width *= 2
        p["bits"] = width
        bundles.setdefault(p["bundle"], []).append(p)
        case.note("m_axi %-15s %-22s bundle %-13s depth %-8d data width %4d bits" %
                  (p["name"], p["type"], p["bundle"], p["depth"], width))
        if width > 1024:
            case.fail("m_axi port %s (%s): %d-bit data width > 1024 (AXI4 maximum); pass it as "
                      "32/64-bit words" % (p["name"], p["type"], width))
    for b, ps in sorted(bundles.items()):
        w = max(p["bits"] for p in ps)
        case.note("bundle %-13s width %4d bits (%s)" % (b, w, ", ".join(p["name"] for p in ps)))


def stream_direction(body, name):
    reads = re.search(r"\b%s\s*\.\s*(read|read_nb|empty)\s*\(|\b%s\s*>>" % (name, name), body)
    writes = re.search(r"\b%s\s*\.\s*(write|write_nb|full)\s*\(|\b%s\s*<<" % (name, name), body)
    return bool(reads), bool(writes)


def check_dataflow(case, flow, sources):
    region = None
    for text in sources.values():
        m = re.search(r"FDM_HLS\(\s*DATAFLOW\s*\)|#\s*pragma\s+HLS\s+DATAFLOW", text, re.I)
        if not m:
            continue
        # the function whose body holds the pragma
        head = text.rfind("\nvoid ", 0, m.start())
        fm = re.match(r"\nvoid\s+(\w+)\s*\(", text[head:])
        region = fm.group(1)
        break
    if region is None:
        case.fail("no DATAFLOW region in the kernel files")
        return
    params, body = find_definition(sources, region)
    case.note("DATAFLOW region: %s" % region)
    variables = {}
    for typ, name in params:
        variables[name] = {"type": typ, "kind": "argument"}
    for m in re.finditer(r"hls::stream\s*<[^;]*?>\s+(\w+)\s*[({;]", body):
        variables[m.group(1)] = {"type": "hls::stream", "kind": "stream"}
    calls = []
    for m in re.finditer(r"FDM_DATAFLOW_PROCESS\s*\(", body):
        args = split_top(body[m.end():matching(body, m.end() - 1, "(", ")")])
        calls.append((args[1], args[2:]))
    if not calls:
        case.fail("no FDM_DATAFLOW_PROCESS in %s" % region)
        return
    readers, writers = {}, {}
    for fn, args in calls:
        fparams, fbody = find_definition(sources, fn)
        if fparams is None:
            case.fail("no definition of process %s" % fn)
            continue
        if len(fparams) != len(args):
            case.fail("process %s: %d arguments for %d parameters" % (fn, len(args), len(fparams)))
            continue
        for arg, (ptype, pname) in zip(args, fparams):
            var = arg.strip()
            if var not in variables:
                case.fail("process %s: argument '%s' is not a variable of the region (an "
                          "expression passed to a process is not canonical)" % (fn, var))
                continue
            if "stream" in ptype:
                r, w = stream_direction(fbody, pname)
                if r == w:
                    case.fail("process %s: stream parameter %s is %s" %
                              (fn, pname, "read and written" if r else "neither read nor "
                               "written in its body (passed on?)"))
                    continue
                (readers if r else writers).setdefault(var, []).append(fn)
            elif "&" in ptype or "*" in ptype or "[]" in ptype:
                if ptype.startswith("const"):
                    readers.setdefault(var, []).append(fn)
                else:
                    writers.setdefault(var, []).append(fn)
            # by value: a scalar (or struct of scalars) copy; may fan out
    for var, info in sorted(variables.items()):
        r, w = readers.get(var, []), writers.get(var, [])
        if info["kind"] == "stream":
            line = "stream   %-20s writer %-22s reader %s" % (var, ",".join(w) or "-",
                                                               ",".join(r) or "-")
            case.note(line)
            if len(w) != 1 or len(r) != 1:
                case.fail("stream %s: %d writers (%s), %d readers (%s); one each required" %
                          (var, len(w), ",".join(w), len(r), ",".join(r)))
        else:
            if not r and not w:
                case.note("argument %-20s by value or unused" % var)
                continue
            case.note("argument %-20s %-30s writer %-14s reader %s" %
                      (var, info["type"], ",".join(w) or "-", ",".join(r) or "-"))
            if len(r) > 1 or len(w) > 1:
                case.fail("%s (%s) passed by reference/pointer to %d readers (%s) and %d writers "
                          "(%s); a non-scalar has one reading and one writing process" %
                          (var, info["type"], len(r), ",".join(r), len(w), ",".join(w)))


COSIM_WRAPPER = """// Generated by hw/hls/vitis_flow_check.py: co-simulation's view of the
// top function's m_axi ports (each pointer's declared depth copied in,
// the written ones copied out).
#include <cstring>
#include <vector>
#include "%(header)s"
namespace fdm {
void fdm_rtl_%(top)s(%(params)s);
void %(top)s(%(params)s) {
%(copy_in)s
  fdm_rtl_%(top)s(%(call)s);
%(copy_out)s
}
}  // namespace fdm
"""


def write_cosim_wrapper(flow, sources, path):
    params, ports = maxi_ports(flow, sources)
    top_file = [f for f, _ in flow["kernel"] if flow["top"] in open(f).read()][0]
    header = re.search(r'#include\s+"([^"]+)"', open(top_file).read()).group(1)
    copy_in, copy_out, call = [], [], []
    for typ, name in params:
        port = next((p for p in ports if p["name"] == name), None)
        if port is None:
            call.append(name)
            continue
        e, d = port["elem"], port["depth"]
        copy_in.append("  std::vector<%s> buf_%s(%d);" % (e, name, d))
        copy_in.append("  std::memcpy(buf_%s.data(), %s, sizeof(%s) * %dul);" % (name, name, e, d))
        call.append("buf_%s.data()" % name)
        if not port["const"]:
            copy_out.append("  std::memcpy(%s, buf_%s.data(), sizeof(%s) * %dul);" %
                            (name, name, e, d))
    text = COSIM_WRAPPER % {
        "header": os.path.join(os.path.dirname(top_file), header), "top": flow["top"],
        "params": ", ".join("%s %s" % (t, n) for t, n in params), "call": ", ".join(call),
        "copy_in": "\n".join(copy_in), "copy_out": "\n".join(copy_out)}
    with open(path, "w") as f:
        f.write(text)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    here = os.path.dirname(os.path.abspath(__file__))
    ap.add_argument("--root", default=os.path.normpath(os.path.join(here, "..", "..")))
    ap.add_argument("--build", default=None, help="scratch directory (default ROOT/.ws/vitis_flow)")
    ap.add_argument("--junit", default=None)
    args = ap.parse_args()
    root = os.path.abspath(args.root)
    build = os.path.abspath(args.build or os.path.join(root, ".ws", "vitis_flow"))
    os.makedirs(build, exist_ok=True)
    cases = []

    def start(name):
        c = Case(name)
        c.t0 = time.time()
        cases.append(c)
        return c

    def done(c):
        c.seconds = time.time() - c.t0
        print("[%s] %s (%.1f s)" % ("PASS" if c.ok else "FAIL", c.name, c.seconds))
        for line in c.log:
            for l in line.splitlines():
                print("    " + l)
        sys.stdout.flush()

    c = start("tcl_file_set")
    try:
        flow = tcl_flow(root, {"CSIM": "1", "CSYNTH": "0", "COSIM": "0"})
        c.note("top %s; kernel files: %s" % (flow["top"], " ".join(
            os.path.basename(f) for f, _ in flow["kernel"])))
        c.note("testbench files: %s" % " ".join(os.path.basename(f) for f, _ in flow["tb"]))
        c.note("kernel -cflags: %s" % " ".join(flow["kernel"][0][1]))
        c.note("testbench -cflags: %s" % " ".join(flow["tb"][0][1]))
        c.note("csim_design -argv: %s" % " ".join(flow["csim"] or []))
        if not flow["kernel"] or not flow["tb"] or flow["csim"] is None or flow["top"] is None:
            c.fail("the Tcl added no kernel / testbench files, no top or no csim_design")
    except Exception as e:  # noqa: BLE001 -- reported as the case's failure
        c.fail(str(e))
        flow = None
    done(c)

    if flow is not None:
        c = start("csim_build")
        exe = compile_and_link(c, flow, os.path.join(build, "csim"), [], [], [])
        done(c)
        c = start("csim_run")
        if exe:
            run_tb(c, exe, flow["csim"], os.path.join(build, "csim"))
        else:
            c.fail("not built")
        done(c)

        sources = kernel_sources(flow)
        for dp in ("float", "fixed"):
            c = start("cosim_build_" + dp)
            exe = None
            try:
                cflow = tcl_flow(root, {"CSIM": "0", "CSYNTH": "0", "COSIM": "1", "DATAPATH": dp})
                cdir = os.path.join(build, "cosim_" + dp)
                os.makedirs(cdir, exist_ok=True)
                wrapper = os.path.join(cdir, "cosim_wrapper.cpp")
                write_cosim_wrapper(cflow, kernel_sources(cflow), wrapper)
                asan = ["-fsanitize=address", "-fno-omit-frame-pointer"]
                kflags = cflow["kernel"][0][1]
                exe = compile_and_link(
                    c, cflow, cdir,
                    ["-DFDM_SYNTHESIZED_CORE=1", "-D%s=fdm_rtl_%s" % (cflow["top"], cflow["top"])]
                    + asan, asan, asan, extra_sources=[(wrapper, kflags + asan)])
            except Exception as e:  # noqa: BLE001
                c.fail(str(e))
            done(c)
            c = start("cosim_run_" + dp)
            if exe and cflow["cosim"] is not None:
                env = dict(os.environ)
                env["ASAN_OPTIONS"] = "detect_leaks=0:abort_on_error=0"
                run_tb(c, exe, cflow["cosim"], cdir, env)
            else:
                c.fail("not built (or no cosim_design in the Tcl)")
            done(c)

        c = start("maxi_width")
        try:
            check_maxi(c, flow, sources, os.path.join(build, "static"))
        except Exception as e:  # noqa: BLE001
            c.fail(str(e))
        done(c)
        c = start("dataflow_channels")
        try:
            check_dataflow(c, flow, sources)
        except Exception as e:  # noqa: BLE001
            c.fail(str(e))
        done(c)

    failures = sum(0 if c.ok else 1 for c in cases)
    if args.junit:
        os.makedirs(os.path.dirname(os.path.abspath(args.junit)), exist_ok=True)
        with open(args.junit, "w") as f:
            f.write('<?xml version="1.0" encoding="UTF-8"?>\n')
            f.write('<testsuite name="vitis_flow_check" tests="%d" failures="%d" errors="0">\n' %
                    (len(cases), failures))
            for c in cases:
                f.write('  <testcase classname="vitis_flow" name=%s time="%.1f">' %
                        (quoteattr(c.name), c.seconds))
                text = escape("\n".join(c.log)[-20000:])
                if not c.ok:
                    first = next((l for l in c.log if l.startswith("FAIL")), "failed")
                    f.write("<failure message=%s>%s</failure>" % (quoteattr(first[:300]), text))
                else:
                    f.write("<system-out>%s</system-out>" % text)
                f.write("</testcase>\n")
            f.write("</testsuite>\n")
    print("vitis_flow_check: %d of %d passed" % (len(cases) - failures, len(cases)))
    return 0 if failures == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
