#!/usr/bin/env python3
"""The source study's results beside busride's: runs configs/studies/source-reproduction.textproto
(in process), a few `busride simulate` runs for the figures the study's text quotes, and
`busride calibrate` for the inputs the study leaves open, then writes docs/reproduction.md
(issue 31). Python 3 standard library only; `scripts/reproduction.sh` is the entry point.

Every number in the report is computed here, from busride's output or by the closed-form checks
below; the study's values come from tests/data/source_study_values.csv.
"""
import argparse
import cmath
import csv
import json
import math
import os
import re
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor, ThreadPoolExecutor

G = 9.81
V40 = 40 / 3.6  # m/s
PRESETS = ("source-appendix", "county29")
ROAD_FILE = {"sine": "sine-waviness", "pulse": "pulse-bump-left", "random": "random",
             "iso8608": "iso-c"}
MODEL_POINT = {"head": "head", "chest": "chest", "thigh": "pelvis"}
STUDY = "configs/studies/source-reproduction.textproto"
SEATS = ("front_passenger", "row3")


def fail(msg):
    sys.stderr.write("reproduction.py: " + msg + "\n")
    sys.exit(1)


def run(cmd, capture=False):
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    if p.returncode != 0:
        fail("command failed (exit %d): %s\n%s%s" % (p.returncode, " ".join(cmd), p.stdout[-2000:],
                                                    p.stderr[-4000:]))
    return p.stdout if capture else None


def read_columns(path):
    with open(path, newline="") as f:
        rows = csv.reader(f)
        header = next(rows)
        cols = [[] for _ in header]
        for r in rows:
            for i, v in enumerate(r):
                cols[i].append(float(v) if v else math.nan)
    return dict(zip(header, cols))


def rms(xs):
    return math.sqrt(sum(x * x for x in xs) / len(xs))


def mean(xs):
    return sum(xs) / len(xs)


def std(xs):
    m = mean(xs)
    return math.sqrt(sum((x - m) ** 2 for x in xs) / (len(xs) - 1))


def spectrum_peaks(job):
    """(xs, fs, limits): the largest single-sided amplitude 2|X(f)|/N (the mean removed) on a
    0.1 Hz grid up to each limit (Hz), by Goertzel's recurrence: [(frequency, amplitude)]."""
    xs, fs, limits = job
    line = spectrum(xs, fs, max(limits))
    return [max(((f, a) for f, a in line if f <= lim + 1e-9), key=lambda fa: fa[1])
            for lim in limits]


def spectrum(xs, fs, f_max, df=0.1):
    """[(f, 2|X(f)|/N)] for f = df, 2·df, … f_max, the mean removed."""
    n = len(xs)
    m = mean(xs)
    x = [v - m for v in xs]
    line = []
    k = 1
    while k * df <= f_max + 1e-9:
        f = k * df
        w = 2 * math.pi * f / fs
        c = 2 * math.cos(w)
        s1 = s2 = 0.0
        for v in x:
            s1, s2 = v + c * s1 - s2, s1
        re_ = s1 - s2 * math.cos(w)
        im_ = s2 * math.sin(w)
        line.append((f, 2 * math.hypot(re_, im_) / n))
        k += 1
    return line


def r2_poly(xs, ys, degree):
    """R² of a least-squares polynomial of the given degree (x scaled to [0, 1])."""
    top = max(xs)
    xs = [x / top for x in xs]
    d = degree + 1
    a = [[sum(x ** (i + j) for x in xs) for j in range(d)] for i in range(d)]
    b = [sum(y * x ** i for x, y in zip(xs, ys)) for i in range(d)]
    m = [row[:] + [bb] for row, bb in zip(a, b)]
    for i in range(d):
        p = max(range(i, d), key=lambda r: abs(m[r][i]))
        m[i], m[p] = m[p], m[i]
        for r in range(d):
            if r != i:
                c = m[r][i] / m[i][i]
                m[r] = [u - c * v for u, v in zip(m[r], m[i])]
    coef = [m[i][d] / m[i][i] for i in range(d)]
    fit = [sum(c * x ** k for k, c in enumerate(coef)) for x in xs]
    my = mean(ys)
    return 1 - sum((y - f) ** 2 for y, f in zip(ys, fit)) / sum((y - my) ** 2 for y in ys)


def g4(x):
    """Four significant figures, plain notation where it reads well."""
    if x is None:
        return "—"
    if x == 0:
        return "0"
    if 1e-3 <= abs(x) < 1e5:
        s = "%.4g" % x
        return s
    return "%.3e" % x


def ratio(b, s):
    if b is None or s in (None, 0):
        return "—"
    return g4(b / s)


def vehicle_numbers(path):
    """Masses and tyre elements of a vehicle file (text format, read with regular expressions:
    the report needs only these)."""
    text = open(path).read()
    masses = [float(m) for m in re.findall(r"bodies\s*{[^}]*?mass_kg:\s*([0-9.eE+-]+)", text)]
    tyres = re.findall(r'name:\s*"tyre_[^"]*"\s*stiffness_n_per_m:\s*([0-9.eE+-]+)\s*'
                       r'damping_n_s_per_m:\s*([0-9.eE+-]+)', text)
    return {"mass": sum(masses), "k": [float(k) for k, _ in tyres],
            "c": [float(c) for _, c in tyres]}


class Busride:
    def __init__(self, exe, root, work):
        self.exe, self.root, self.work = exe, root, work

    def path(self, *p):
        return os.path.join(self.work, *p)

    def sweep(self):
        out = self.path("sweep")
        run([self.exe, "sweep", os.path.join(self.root, STUDY), "--executor", "in-process",
             "--workers", "2", "--out", out, "--no-report", "--progress", "none"])
        m = {}
        with open(os.path.join(out, "results.csv"), newline="") as f:
            for r in csv.DictReader(f):
                kind = "fsweep" if r["sweep"].startswith("fsweep") else "roads"
                key = (r["vehicle"], kind, r["road"], float(r["speed_kmh"]), r["seat"], r["point"],
                       r["metric"])
                m[key] = float(r["value"])
        return m

    def simulate(self, name, args):
        out = self.path(name + ".csv")
        run([self.exe, "simulate"] + args + ["--duration-s", "10", "--rate-hz", "1000",
                                             "--out", out])
        return read_columns(out)

    def occupant_response_csv(self):
        out = self.path("occupant-response.csv")
        run([self.exe, "occupant-response", "--occupant", "source-4dof", "--f-max-hz", "30",
             "--csv", out])
        return out

    def modes(self, preset):
        return json.loads(run([self.exe, "modes", "--preset", preset, "--json"], capture=True))

    def calibrate(self, name, target_csv, ref_col, model_col, vary, args):
        out = self.path("cal-" + name)
        text = run([self.exe, "calibrate", target_csv, "--map", ref_col + "=" + model_col,
                    "--vary", vary] + args + ["--duration-s", "10", "--rate-hz", "1000",
                                              "--out", out, "--json"], capture=True)
        lines = [ln for ln in text.splitlines() if ln.startswith("{")]
        if not lines:
            fail("calibrate printed no JSON for " + name)
        return json.loads(lines[-1])


# --------------------------------------------------------------------------------------------
# The report


class Report:
    def __init__(self):
        self.parts = []
        self.rows = 0  # table rows of the study's values
        self.compared = []  # (study, verbatim, county29) of every row busride computes

    def add(self, text=""):
        self.parts.append(text)

    def table(self, rows):
        self.rows += len(rows)
        self.compared += [(r["study"], r["verb"], r["county"]) for r in rows
                          if r.get("verb") is not None and r.get("county") is not None and
                          r["study"] != 0 and r.get("stat", True) and r["unit"] != "Hz"]
        self.add("| cell | study | busride verbatim | busride county29 | verbatim ÷ study | "
                 "county29 ÷ study | why they differ |")
        self.add("|---|---|---|---|---|---|---|")
        for r in rows:
            self.add("| %s | %s | %s | %s | %s | %s | %s |" % (
                r["cell"], (g4(r["study"]) + " " + r["unit"]).strip(), g4(r.get("verb")), g4(r.get("county")),
                ratio(r.get("verb"), r["study"]), ratio(r.get("county"), r["study"]), r["why"]))
        self.add()

    def text(self):
        return "\n".join(self.parts).rstrip() + "\n"


def load_study_values(path):
    vals = {}
    order = []
    with open(path, newline="") as f:
        rows = csv.DictReader(ln for ln in f if not ln.startswith("#"))
        for r in rows:
            key = (r["table"], r["row"], r["column"])
            r["value"] = float(r["value"])
            vals[key] = r
            order.append(key)
    return vals, order


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--busride", required=True, help="the busride executable")
    ap.add_argument("--root", required=True, help="the busride source folder")
    ap.add_argument("--out", required=True, help="report to write (docs/reproduction.md)")
    ap.add_argument("--work", help="folder for the runs (default: a temporary one, removed)")
    a = ap.parse_args()
    if not (os.path.isfile(a.busride) and os.access(a.busride, os.X_OK)):
        sys.stderr.write("reproduction.py: --busride %s: no such executable\n" % a.busride)
        sys.exit(2)
    if a.work:
        os.makedirs(a.work, exist_ok=True)
        build(a, a.work)
    else:
        with tempfile.TemporaryDirectory(prefix="busride-repro-") as w:
            build(a, w)


def build(a, work):
    root = os.path.abspath(a.root)
    os.chdir(root)
    b = Busride(os.path.abspath(a.busride), root, work)
    sv, order = load_study_values(os.path.join(root, "tests/data/source_study_values.csv"))
    S = lambda t, r, c: sv[(t, r, c)]["value"]  # noqa: E731

    m = b.sweep()

    def metric(preset, kind, road, speed, seat, point, name):
        key = (preset, kind, road, float(speed), seat, point, name)
        if key not in m:
            fail("no result %s in the sweep" % (key,))
        return m[key]

    # 40 km/h time histories with the vehicle's coordinates, every road and preset.
    keys = [(p, road) for p in PRESETS for road in ROAD_FILE]
    with ThreadPoolExecutor(max_workers=2) as pool:  # two cores; each run is one process
        runs = list(pool.map(lambda k: b.simulate("ts-%s-%s" % k, [
            "--preset", k[0], "--road", "file", "--road-file",
            "configs/roads/%s.textproto" % ROAD_FILE[k[1]], "--speed-kmh", "40", "--seats",
            ",".join(SEATS), "--states"]), keys))
    ts = dict(zip(keys, runs))
    veh = {p: vehicle_numbers(os.path.join(root, "configs/vehicles/%s.textproto" % p))
           for p in PRESETS}
    heave_mode = {}
    for p in PRESETS:
        md = [x for x in b.modes(p)["modes"] if x["dominant_dof"] == "body.heave"]
        heave_mode[p] = md[0]["frequency_hz"]

    rep = Report()
    rep.add("# The source study reproduced")
    rep.add()
    rep.add("<!-- Generated by scripts/reproduction.sh from configs/studies/source-reproduction."
            "textproto and tests/data/source_study_values.csv; do not edit (the test "
            "reproduction_report fails when this file is stale). -->")
    rep.add()
    rep.add(
        "Every value of the source study's tables 3.3, 3.4, 3.6, 3.7, 3.8 and 4.4 and the figures "
        "its text quotes, beside busride's. *verbatim* is the study's own vehicle "
        "(`source-appendix`: its appendix 2.2 as printed, on its own two-seat layout), "
        "*county29* busride's physically consistent coach; both carry the study's 4-DOF "
        "occupant (`source-4dof`, its table 2.2). The cases are "
        "`configs/studies/source-reproduction.textproto` (10 s at 1 kHz, as the study runs "
        "them), run in process; a ratio is busride's value divided by the study's. The study's "
        "values, with their tables and sections, are `tests/data/source_study_values.csv`.")
    rep.add()
    rep.add("Regenerate with `scripts/reproduction.sh` (about half a minute); "
            "`ctest -R reproduction_report` fails when this file differs from what the "
            "current busride gives.")
    rep.add()

    summary_at = len(rep.parts)

    # ---------------------------------------------------------------- assumptions, calibration
    sine_lambda = 5.0
    f_sine = V40 / sine_lambda
    def calibrate_scaled(name, preset, args, column, study_value, busride_value, vary_path, start,
                         hi, what, unit, plaus):
        """Fit the input so busride's figure equals the study's: the target record is busride's
        own record of that case scaled by study / busride (the study's records are not public),
        so the fit is the input whose figure is the study's; linearity gives the same value."""
        model = b.simulate("cal-model-" + name, args)
        tgt = b.path("cal-target-%s.csv" % name)
        k = study_value / busride_value
        with open(tgt, "w") as f:
            f.write("time_s,study_%s_z\n" % column.split(".")[1])
            for t, v in zip(model["time_s"], model[column]):
                f.write("%.9f,%.12g\n" % (t, v * k))
        res = b.calibrate(name, tgt, "study_%s_z" % column.split(".")[1], column,
                          "%s=%g:%g" % (vary_path, 1e-4, hi), args)
        par = res["parameters"][0]
        pair = res["pairs"][0]
        return {"name": name, "preset": preset, "what": what, "path": vary_path,
                "start": start, "value": par["value"], "linear": start * k, "r2": pair["r2"],
                "unit": unit, "plaus": plaus(par["value"])}

    def sine_plaus(lam):
        def p(amp):
            acc = (2 * math.pi * V40 / lam) ** 2 * amp
            ok = amp <= 0.05 and acc <= G
            return ("%s: the road's own vertical acceleration under the wheel (2πv/λ)²·A = %s "
                    "m/s² (%s g)%s" % ("plausible" if ok else "not plausible", g4(acc),
                                        g4(acc / G),
                                        "" if amp <= 0.05 else
                                        ", and a %s mm wave is no paved road" % g4(amp * 1000)))
        return p

    def random_plaus(r):
        ok = r <= 0.016
        return ("%s: ISO 8608 class C has σ = 16 mm over 0.01-10 cycle/m; %s mm r.m.s. over "
                "0.5-50 m wavelengths is %s" % ("plausible" if ok else "not plausible",
                                              g4(r * 1000), "within it" if ok else
                                              "%s× class C" % g4(r / 0.016)))

    sine_args = lambda p: ["--preset", p, "--road", "file", "--road-file",  # noqa: E731
                           "configs/roads/sine-waviness.textproto", "--speed-kmh", "40",
                           "--seats", "front_passenger"]
    random_args = lambda p: ["--preset", p, "--road", "file", "--road-file",  # noqa: E731
                             "configs/roads/random.textproto", "--speed-kmh", "40",
                             "--seats", "front_passenger"]
    jobs = []  # (key, arguments of calibrate_scaled), run two at a time below
    for p in PRESETS:
        hr = rms(ts[(p, "sine")]["front_passenger.head.acc_z"])
        jobs.append(((p, "sine"), (
            "sine-" + p, p, sine_args(p), "front_passenger.head.acc_z", S("3.4", "sine", "head"),
            hr, "road.sine.amplitude_m", 0.02, 2.0,
            "sine road amplitude A (λ = 5 m) for table 3.4's head r.m.s. %s m/s²" %
            g4(S("3.4", "sine", "head")), "m", sine_plaus(sine_lambda))))
        hr = rms(ts[(p, "random")]["front_passenger.head.acc_z"])
        jobs.append(((p, "random"), (
            "random-" + p, p, random_args(p), "front_passenger.head.acc_z",
            S("3.4", "random", "head"), hr, "road.random.rms_m", 0.005, 2.0,
            "random road r.m.s. (0.5-50 m) for table 3.4's head r.m.s. %s m/s²" %
            g4(S("3.4", "random", "head")), "m", random_plaus)))
        for hz in (10, 100):
            lam = V40 / hz
            args = ["--preset", p, "--road", "sine", "--amplitude-m", "0.02", "--wavelength-m",
                    "%.12g" % lam, "--speed-kmh", "40", "--seats", "front_passenger"]
            aw = metric(p, "fsweep", "sine-%dhz" % hz, 40, "front_passenger", "head", "a_w")
            hi = max(2.0, 20 * 0.02 * S("3.6", "simulink", "%dHz" % hz) / aw)
            jobs.append(((p, "f%d" % hz), (
                "f%d-%s" % (hz, p), p, args, "front_passenger.head.acc_z",
                S("3.6", "simulink", "%dHz" % hz), aw, "road.sine.amplitude_m", 0.02, hi,
                "frequency-sweep amplitude at %d Hz for table 3.6's head a_w %s m/s²" %
                (hz, g4(S("3.6", "simulink", "%dHz" % hz))), "m", sine_plaus(lam))))
    with ThreadPoolExecutor(max_workers=2) as pool:
        cal_rows = list(pool.map(lambda j: calibrate_scaled(*j[1]), jobs))
    cal = {j[0]: r["value"] for j, r in zip(jobs, cal_rows)}
    for r in cal_rows:  # the models are linear: a fit that misses the scaling did not converge
        if abs(r["value"] - r["linear"]) > 1e-2 * r["linear"]:
            fail("calibration %s ended at %g, not at %g (assumed input × study ÷ busride)" %
                 (r["name"], r["value"], r["linear"]))

    rep.add("## Assumptions and the inputs that would reproduce the study")
    rep.add()
    rep.add("The study states its roads by formula only (§3.1) and gives no amplitude for the "
            "sine and random roads nor for the frequency sweep of tables 3.6-3.8. busride "
            "assumes:")
    rep.add()
    rep.add("- **sine road** (eq. 3.1, f = v/λ): A = 20 mm, λ = 5 m (%s Hz at 40 km/h), both "
            "tracks in phase;" % g4(f_sine))
    rep.add("- **pulse road** (eq. 3.2): the test-track obstacle of chapter 4, a half sine "
            "200 mm long and 60 mm high, under the left wheels only (§3.4.2.2 c), met after "
            "5 m;")
    rep.add("- **random road** (eq. 3.3): 200 sines of equal amplitude, wavelengths 0.5-50 m, "
            "5 mm r.m.s., left and right independent;")
    rep.add("- **ISO 8608 class C** as stated (Φ(Ω0 = 1 rad/m) = 16·10⁻⁶ m³, i.e. Gd(0.1 "
            "cycle/m) = 256·10⁻⁶ m³), band 0.01-10 cycle/m, but with the square root its "
            "eq. 3.5 omits (see table 3.4);")
    rep.add("- **frequency sweep** (tables 3.6-3.8, \"sine excitation, 40 km/h\"): the sine road "
            "of 20 mm at wavelength v/f, so that the wheels are excited at f = 10 … 100 Hz; "
            "front passenger.")
    rep.add()
    rep.add("`busride calibrate` then finds the input that reproduces the study's figure. The "
            "study's records are not public, so the target record is busride's own record of "
            "the case scaled to the study's figure; the fit is the input whose figure equals "
            "the study's, and because every model here is linear it must equal the assumed "
            "input × study ÷ busride (the column *by linearity*), which checks the fit. A road "
            "amplitude counts as plausible when it is at most 50 mm and the road's own vertical "
            "acceleration under the wheel stays below 1 g (beyond it a wheel, held on the road "
            "by the vehicle's weight, leaves it); a random road when its r.m.s. is within ISO "
            "8608 class C's.")
    rep.add()
    rep.add("| input | vehicle | assumed | calibrated | by linearity | R² of the fit | "
            "plausible? |")
    rep.add("|---|---|---|---|---|---|---|")
    for c in cal_rows:
        rep.add("| %s (`%s`) | %s | %s %s | %s %s | %s %s | %s | %s |" % (
            c["what"], c["path"], c["preset"], g4(c["start"]), c["unit"], g4(c["value"]),
            c["unit"], g4(c["linear"]), c["unit"], "%.6f" % c["r2"], c["plaus"]))
    rep.add()

    # ---------------------------------------------------------------- the tyre, closed form
    vb = veh["source-appendix"]
    kt, ct, mt = sum(vb["k"]), sum(vb["c"]), vb["mass"]
    w_s = 2 * math.pi * f_sine
    tyre_acc = abs(complex(kt, w_s * ct)) * 0.02 / mt  # amplitude, whole vehicle on its tyres
    rep.add("## Why the verbatim vehicle hardly moves")
    rep.add()
    rep.add(
        "The appendix's tyres are %s N/m and %s N·s/m each (a 7.00R16 tyre is about "
        "0.4-0.8 MN/m). Its %s kg (all bodies) then float on %s N/m in all: the body's heave "
        "mode is at %s Hz (busride `modes`; county29: %s Hz). Above that mode the vehicle is a "
        "free mass pushed by the tyres, and its acceleration is |Σk + jωΣc|·A / M: on the sine "
        "road at %s Hz, |%s + j·%s·%s|·0.02 / %s = %s m/s² amplitude (%s m/s² r.m.s.), against "
        "%s m/s² r.m.s. busride computes at the front passenger's floor. The study's r.m.s. "
        "values near 0.4 m/s² cannot come from this vehicle with any road of centimetres; the "
        "appendix's units do not rescue it either: read as kgf/m (× 9.81) the tyre is %s N/m, "
        "still %s× too soft for 0.65 MN/m." % (
            g4(vb["k"][0]), g4(vb["c"][0]), g4(mt), g4(kt), g4(heave_mode["source-appendix"]),
            g4(heave_mode["county29"]), g4(f_sine), g4(kt), g4(w_s), g4(ct), g4(mt),
            g4(tyre_acc), g4(tyre_acc / math.sqrt(2)),
            g4(rms(ts[("source-appendix", "sine")]["front_passenger.floor.acc_z"])),
            g4(vb["k"][0] * G), g4(650000 / (vb["k"][0] * G))))
    rep.add()

    # ---------------------------------------------------------------- table 3.3
    rep.add("## Table 3.3: head a_w, front passenger, pulse road")
    rep.add()
    speeds = [20, 40, 60, 80, 100]
    aw = {(p, s): metric(p, "roads", "pulse", s, "front_passenger", "head", "a_w")
          for p in PRESETS for s in speeds}
    rows = []
    for key in order:
        if key[0] != "3.3":
            continue
        s = int(key[2].replace("kmh", ""))
        rows.append({"cell": "%s, %d km/h" % (key[1].replace("_", " "), s),
                     "study": sv[key]["value"], "unit": "m/s²", "verb": aw[("source-appendix", s)],
                     "county": aw[("county29", s)], "why": "note 3.3"})
    rep.table(rows)
    # A cumulative r.m.s. r_k over samples 1..k changes by r_{k+1}² − r_k² = (a_{k+1}² − r_k²)/(k+1).
    need = []
    for s in speeds:
        r0, r1 = S("3.3", "sample_9998", "%dkmh" % s), S("3.3", "sample_9999", "%dkmh" % s)
        a2 = r0 * r0 + 9999 * (r1 * r1 - r0 * r0)
        need.append((s, a2))
    drift = max(max(abs(S("3.3", "sample_3", "%dkmh" % s) - S("3.3", "sample_2", "%dkmh" % s)),
                    abs(S("3.3", "sample_10000", "%dkmh" % s) -
                        S("3.3", "sample_9999", "%dkmh" % s))) for s in speeds)
    falling = all(aw[("county29", x)] > aw[("county29", y)] for x, y in zip(speeds, speeds[1:]))
    hd = ts[("county29", "pulse")]["front_passenger.head.acc_z"]
    late = max(abs(x) for x in hd[-1000:])
    rep.add(
        "Note 3.3. busride's column is the head's a_w over the whole 10 s. The study's rows are "
        "labelled as sample numbers of the 10 s record, but they cannot be samples of one "
        "running r.m.s.: for a cumulative r.m.s. r_k of samples 1…k, r_{k+1}² − r_k² = "
        "(a_{k+1}² − r_k²)/(k+1), so the printed step from sample 9998 to 9999 needs a head "
        "acceleration with a² = %s m²/s⁴ at 9.999 s (a negative a² is no real "
        "acceleration), while busride's county29 head at 40 km/h moves by at most %s m/s² in the "
        "last second, "
        "8 s after the bump. And a column changes by up to %s m/s² from one row to the next at "
        "both ends of the record: 10 000 such steps would move it by %s m/s². The study's a_w "
        "falls as the speed rises; busride's county29 a_w %s (%s → %s m/s² from 20 to "
        "100 km/h: a shorter event in the same 10 s window). The level differs because the verbatim tyres pass "
        "almost nothing (above), and because an a_w over 10 s of a bump that lasts about a "
        "second scales with 1/√(window): the study does not say over which window its a_w is "
        "taken." % (", ".join("%s (%d km/h)" % (g4(a2), s) for s, a2 in need), g4(late),
                     g4(drift), g4(drift * 10000),
                     "does too" if falling else "does not fall at every step",
                     g4(aw[("county29", 20)]), g4(aw[("county29", 100)])))
    rep.add()

    # ---------------------------------------------------------------- table 3.4
    rep.add("## Table 3.4: r.m.s. acceleration, front passenger, 40 km/h")
    rep.add()
    rows = []
    why = {"sine": "sine amplitude and wavelength not stated (note 3.4 a)",
           "pulse": "window length; r.m.s. vs a_w; 9.81 m/s² (note 3.4 b)",
           "random": "random road's amplitude not stated (note 3.4 c)",
           "iso8608": "eq. 3.5 without √; tyre (note 3.4 d)"}
    for key in order:
        if key[0] != "3.4":
            continue
        road, pt = key[1], key[2]
        v = {p: metric(p, "roads", road, 40, "front_passenger", MODEL_POINT[pt], "rms")
             for p in PRESETS}
        rows.append({"cell": "%s, %s" % (road, pt), "study": sv[key]["value"], "unit": "m/s²",
                     "verb": v["source-appendix"], "county": v["county29"],
                     "why": "verbatim: the tyre; " + why[road]})
    rep.table(rows)
    c29 = lambda road, pt, name: metric("county29", "roads", road, 40,  # noqa: E731
                                       "front_passenger", MODEL_POINT[pt], name)
    rep.add(
        "Note 3.4 a (sine). The study names A and λ but gives neither. busride's county29 head "
        "r.m.s. is %s m/s² with A = 20 mm, λ = 5 m; A = %s mm reproduces the study's %s "
        "(calibrated above). The verbatim vehicle would need A = %s m." % (
            g4(c29("sine", "head", "rms")), g4(cal[("county29", "sine")] * 1000),
            g4(S("3.4", "sine", "head")), g4(cal[("source-appendix", "sine")])))
    rep.add()
    pr, pa = S("3.4", "pulse", "head"), S("3.3", "sample_10000", "40kmh")
    ratio_c = c29("pulse", "head", "a_w") / c29("pulse", "head", "rms")
    hidden = math.sqrt(max(0.0, pr * pr - (pa / ratio_c) ** 2))
    rep.add(
        "Note 3.4 b (pulse). The bump is stated (60 mm × 200 mm), so the difference is the "
        "model and the rating. For the same case the study gives an r.m.s. of %s (table 3.4) "
        "but an a_w of %s (table 3.3, 40 km/h), a_w/r.m.s. = %s; busride's county29 gives "
        "a_w/r.m.s. = %s for this transient. Wk passes little below 0.5 Hz and nothing at 0 Hz, "
        "so the study's r.m.s. would hold √(%s² − (%s/%s)²) = %s m/s² that Wk does not see: "
        "the static 9.81 m/s² the study says its curves start from (§3.4.2.1 a), left in part "
        "of the record, would do that. The response to a one-second event also falls with "
        "the window as 1/√T (busride's record starts 5 m before the bump: the study does not say "
        "where its bump lies in its 10 s)." % (
            g4(pr), g4(pa), g4(pa / pr), g4(ratio_c), g4(pr), g4(pa), g4(ratio_c), g4(hidden)))
    rep.add()
    rep.add(
        "Note 3.4 c (random). The study gives the form of eq. 3.3 but no amplitudes. busride's "
        "5 mm r.m.s. road gives county29 %s m/s² at the head; %s mm reproduces the study's "
        "%s (calibrated above)." % (g4(c29("random", "head", "rms")),
                                     g4(cal[("county29", "random")] * 1000),
                                     g4(S("3.4", "random", "head"))))
    rep.add()
    # eq. 3.5 as printed: amplitude 2·Φ(Ω)·ΔΩ instead of √(2·Φ(Ω)·ΔΩ), 1000 bins over 0.01-10
    # cycle/m in Ω = 2πn, Φ(Ω) = Φ0·Ω^−2 with Φ0 = 16e-6 m³ at Ω0 = 1 rad/m.
    phi0, o1, o2, nb = 16e-6, 2 * math.pi * 0.01, 2 * math.pi * 10.0, 1000
    do = (o2 - o1) / nb
    centres = [math.sqrt((o1 + i * do) * (o1 + (i + 1) * do)) for i in range(nb)]
    var_ok = sum(phi0 * o ** -2 * do for o in centres)
    var_printed = sum((2 * phi0 * o ** -2 * do) ** 2 / 2 for o in centres)
    rep.add(
        "Note 3.4 d (ISO 8608). Class C is stated. With the square root, 1000 bins over "
        "0.01-10 cycle/m give σ = %s mm (the class's %s mm: the study's Φ(Ω0) = 16·10⁻⁶ m³ "
        "rounds Gd(n0)·2π·n0² = %s·10⁻⁶ m³); eq. 3.5 as printed, amplitude "
        "2·Φ(Ω_i)·ΔΩ, gives σ = %s mm, a road %s× smoother, whose busride response would be "
        "%s× smaller than the correct road's (the model is linear). Neither reaches the study's "
        "%s m/s² with the appendix's tyres (verbatim: %s m/s²); county29 on the correct road "
        "gives %s m/s², %s× the study. The study's r.m.s. is unweighted; busride's county29 "
        "a_w for the case is %s m/s², which is what ISO 2631-1's comfort bands (its table "
        "3.5) take." % (
            g4(math.sqrt(var_ok) * 1000), g4(math.sqrt(256e-6 * 0.01 * (1 / 0.01 - 1 / 10)) * 1000),
            g4(256e-6 * 2 * math.pi * 0.01 * 1e6),
            g4(math.sqrt(var_printed) * 1000), g4(math.sqrt(var_ok / var_printed)),
            g4(math.sqrt(var_ok / var_printed)), g4(S("3.4", "iso8608", "head")),
            g4(metric("source-appendix", "roads", "iso8608", 40, "front_passenger", "head",
                      "rms")), g4(c29("iso8608", "head", "rms")),
            g4(c29("iso8608", "head", "rms") / S("3.4", "iso8608", "head")),
            g4(c29("iso8608", "head", "a_w"))))
    rep.add()

    # ---------------------------------------------------------------- tables 3.6-3.8
    freqs = list(range(10, 101, 10))
    for t, pt in (("3.6", "head"), ("3.7", "chest"), ("3.8", "thigh")):
        rep.add("## Table %s: %s a_w, front passenger, sine excitation 10-100 Hz at 40 km/h" %
                (t, pt))
        rep.add()
        v = {(p, hz): metric(p, "fsweep", "sine-%dhz" % hz, 40, "front_passenger",
                             MODEL_POINT[pt], "a_w") for p in PRESETS for hz in freqs}
        rows = []
        bad_pct = []
        den = {}
        for hz in freqs:
            s_, f_ = S(t, "simulink", "%dHz" % hz), S(t, "fem", "%dHz" % hz)
            printed = S(t, "difference", "%dHz" % hz)
            by_s, by_f = abs(s_ - f_) / s_ * 100, abs(s_ - f_) / f_ * 100
            den[hz] = ("own model" if abs(by_s - printed) <= abs(by_f - printed) else "FE model")
            if min(abs(by_s - printed), abs(by_f - printed)) > 0.06 * printed + 0.05:
                bad_pct.append("%d Hz: printed %s %%, |S−F|/S = %s %%, |S−F|/F = %s %%" % (
                    hz, g4(printed), g4(by_s), g4(by_f)))
            for row in ("simulink", "fem"):
                rows.append({"cell": "%d Hz, %s" % (hz, "own model" if row == "simulink"
                                                    else "FE model"),
                             "study": S(t, row, "%dHz" % hz), "unit": "m/s²",
                             "verb": v[("source-appendix", hz)], "county": v[("county29", hz)],
                             "why": "excitation amplitude not stated; occupant filters "
                                    "(note %s)" % t})
            rows.append({"cell": "%d Hz, difference" % hz, "study": printed, "unit": "%",
                         "verb": None, "county": None,
                         "why": "the study's two models: the difference S − F divided by "
                                "the %s's value (note %s)" % (den[hz], t)})
        rep.table(rows)
        flo = {p: metric(p, "fsweep", "sine-100hz", 40, "front_passenger", "floor", "a_wz")
               for p in PRESETS}
        flo10 = {p: metric(p, "fsweep", "sine-10hz", 40, "front_passenger", "floor", "a_wz")
                 for p in PRESETS}
        dens = sorted(set(den.values()))
        note = (
            "Note %s. The study's excitation has no amplitude; busride's is 20 mm at every "
            "frequency. The study's %s stays within %s-%s m/s² from 10 to 100 Hz (%s at 100 Hz "
            "against %s at 10 Hz); a vehicle on tyres carrying a seated body on a cushion "
            "attenuates more and more above their modes: county29's floor a_w falls from %s to %s m/s² and the %s from %s to %s "
            "m/s² between 10 and 100 Hz, the body transmitting %s of its floor at 100 Hz." % (
                t, pt, g4(min(S(t, "simulink", "%dHz" % hz) for hz in freqs)),
                g4(max(S(t, "simulink", "%dHz" % hz) for hz in freqs)),
                g4(S(t, "simulink", "100Hz")), g4(S(t, "simulink", "10Hz")),
                g4(flo10["county29"]), g4(flo["county29"]), pt, g4(v[("county29", 10)]),
                g4(v[("county29", 100)]), g4(v[("county29", 100)] / flo["county29"])))
        if t == "3.6":
            note += (
                " The road amplitude that would give the study's head figure (calibrated above) "
                "is %s m at 10 Hz and %s m at 100 Hz for county29 (%s and %s m verbatim): no "
                "road, and no wheel on one, moves like that." % (
                    g4(cal[("county29", "f10")]), g4(cal[("county29", "f100")]),
                    g4(cal[("source-appendix", "f10")]), g4(cal[("source-appendix", "f100")])))
        note += (" The printed differences divide by the %s's value%s." % (
            " and at other frequencies the ".join(dens) if len(dens) > 1 else dens[0],
            "" if not bad_pct else "; these follow from neither: " + "; ".join(bad_pct)))
        rep.add(note)
        rep.add()

    # ---------------------------------------------------------------- R² of fig. 3.29
    rep.add("## §3.5.4: R² of acceleration against frequency")
    rep.add()
    rows = []
    notes = []
    follows, transposed, higher = [], [], []
    for t, pt in (("3.6", "head"), ("3.7", "chest"), ("3.8", "thigh")):
        b_r2 = {p: r2_poly(freqs, [metric(p, "fsweep", "sine-%dhz" % hz, 40, "front_passenger",
                                          MODEL_POINT[pt], "a_w") for hz in freqs], 1)
                for p in PRESETS}
        for row, col in (("r2_simulink", "simulink"), ("r2_fem", "fem")):
            ys = [S(t, col, "%dHz" % hz) for hz in freqs]
            printed = S("3.5.4", row, pt)
            lin = r2_poly(freqs, ys, 1)
            match = [d for d in range(1, 7) if abs(r2_poly(freqs, ys, d) - printed) < 0.005]
            rows.append({"cell": "%s, %s" % (pt, "own model" if col == "simulink" else "FE model"),
                         "study": printed, "unit": "", "verb": b_r2["source-appendix"],
                         "county": b_r2["county29"], "why": "note R²", "stat": False})
            name = "%s %s" % (pt, "own model" if col == "simulink" else "FE model")
            if 1 in match:
                follows.append(name)
            elif match:
                higher.append(name)
            elif sorted("%.4f" % lin) == sorted("%.4f" % printed):
                transposed.append("%s (printed %.4f, computed %.4f)" % (name, printed, lin))
            notes.append("%s %s: printed %s, linear fit of the printed table %s%s" % (
                pt, "own model" if col == "simulink" else "FE model", g4(printed), g4(lin),
                "" if not match else " (degree %s within 0.005)" % ",".join(map(str, match))))
    rep.table(rows)
    rep.add(
        "Note R². Eq. 3.8 correlates the acceleration with the frequency, so R² is that of a "
        "straight line through a table's row. busride's columns are the linear R² of its a_w "
        "over 10-100 Hz. Recomputed from the study's own tables (polynomials of degree 1-6 "
        "tried): " + "; ".join(notes) + ". The printed R² follows from its table for " +
        (", ".join(follows) or "none") + (" and, with two digits swapped, for " +
                                         ", ".join(transposed) if transposed else "") +
        ("; a polynomial of higher degree gives it for " + ", ".join(higher) if higher else "") +
        "; for the others no polynomial of degree 1-6 gives it. An R² against frequency "
        "measures no agreement between two models in any case.")
    rep.add()

    # ---------------------------------------------------------------- table 4.4
    rep.add("## Table 4.4: floor acceleration, measured against simulated, 40 km/h")
    rep.add()
    fl = {p: ts[(p, "iso8608")]["front_passenger.floor.acc_z"] for p in PRESETS}
    rows = []
    for key in order:
        if key[0] != "4.4":
            continue
        r = key[1]
        verb = county = None
        if r == "mean_simulated":
            verb, county = mean(fl["source-appendix"]), mean(fl["county29"])
        elif r == "std":
            verb, county = std(fl["source-appendix"]), std(fl["county29"])
        rows.append({"cell": sv[key]["what"].split(",")[0], "study": sv[key]["value"],
                     "unit": sv[key]["unit"].replace("^2", "²").replace("^4", "⁴").replace("1", ""),
                     "verb": verb, "county": county,
                     "why": "busride: ISO 8608 class C, front passenger (note 4.4)"
                     if verb is not None else "needs the measurement (note 4.4)"})
    rep.table(rows)
    mae, mse, rmse_ = S("4.4", "mae", "pair"), S("4.4", "mse", "pair"), S("4.4", "rmse", "pair")
    s1, rr = S("4.4", "std", "q1_mp"), S("4.4", "correlation", "pair")
    dm = S("4.4", "mean_simulated", "q1_mp") - S("4.4", "mean_measured", "q1_tn")

    def sigma2(msev):
        # MSE = Δμ² + σ1² + σ2² − 2rσ1σ2 solved for the measured σ2 (the larger root).
        disc = (rr * s1) ** 2 - (s1 * s1 + dm * dm - msev)
        return rr * s1 + math.sqrt(disc) if disc >= 0 else None
    rep.add(
        "Note 4.4. The measurements are not public, so busride can only give the simulated "
        "side (its floor on ISO 8608 class C, which the study's chapter 4 names as the test "
        "road's nearest class) and check the table against itself. MAE ≤ RMSE holds for any "
        "data, but the table gives MAE %s > RMSE %s. RMSE = √MSE does not hold either: "
        "√%s = %s, and %s² = %s. With the table's means, standard deviation %s and r = %s, "
        "MSE = Δμ² + σ₁² + σ₂² − 2rσ₁σ₂ needs a measured σ₂ = %s m/s² for its MSE and %s for its "
        "RMSE. Its MAPE (eq. 4.9) divides by the simulated signal, whose mean is %s m/s²: a "
        "zero-mean signal crossing zero makes that sum unbounded, so %s (read as 11.3 %%) says "
        "nothing; busride's `compare` reports both denominators and excludes samples near "
        "zero. The simulated σ itself: busride's county29 floor on class C has σ = %s m/s², "
        "%s× the study's %s; the study's test road is only near class C (§4.3), and its own "
        "simulation ran on the appendix's tyres (busride verbatim: σ = %s m/s²)." % (
            g4(mae), g4(rmse_), g4(mse), g4(math.sqrt(mse)), g4(rmse_),
                   g4(rmse_ * rmse_), g4(s1), g4(rr), g4(sigma2(mse)), g4(sigma2(rmse_ ** 2)),
                   g4(S("4.4", "mean_simulated", "q1_mp")), g4(S("4.4", "mape", "pair")),
                   g4(std(fl["county29"])), g4(std(fl["county29"]) / s1), g4(s1),
                   g4(std(fl["source-appendix"]))))
    rep.add()

    # ---------------------------------------------------------------- text figures
    rep.add("## Figures the study's text quotes (40 km/h)")
    rep.add()
    rows = []
    fig = {}
    for p in PRESETS:
        d = ts[(p, "sine")]
        hv = d["body.heave"]
        vr = d["body.heave.rate"]
        acc = [(vr[i + 1] - vr[i - 1]) / 0.002 for i in range(1, len(vr) - 1)]
        fig[(p, "body_heave_peak")] = max(abs(x) for x in hv) * 1000
        fig[(p, "body_acc_peak")] = max(abs(x) for x in acc)
        dp = ts[(p, "pulse")]
        zs = dp["front_passenger.floor.z"] + dp["row3.floor.z"]
        vs = dp["front_passenger.floor.vel_z"] + dp["row3.floor.vel_z"]
        fig[(p, "seat_disp_min")], fig[(p, "seat_disp_max")] = min(zs) * 1000, max(zs) * 1000
        fig[(p, "seat_vel_min")], fig[(p, "seat_vel_max")] = min(vs), max(vs)
        fig[(p, "chest_rms")] = metric(p, "roads", "pulse", 40, "front_passenger", "chest", "rms")
        for seat in SEATS:
            for pt in ("head", "chest", "thigh"):
                fig[(p, "initial_peak_%s_%s" % (pt, seat))] = max(
                    abs(x) for x in dp["%s.%s.acc_z" % (seat, MODEL_POINT[pt])])
    # Spectra: the head on every road to 20 Hz (§3.4.2.2), every point on the sine road to 30 Hz
    # (§3.5.3's peaks lie at 4-16 Hz), the floor at the seats to 20 Hz (fig. 3.7).
    jobs = []
    for p in PRESETS:
        for seat in SEATS:
            for road in ("pulse", "iso8608"):
                jobs.append(((p, "head_spectrum_peak_" + seat, road),
                             (ts[(p, road)][seat + ".head.acc_z"], 1000.0, (20.0,))))
            for pt in ("head", "chest", "thigh"):
                jobs.append(((p, "sine", pt, seat),
                             (ts[(p, "sine")]["%s.%s.acc_z" % (seat, MODEL_POINT[pt])], 1000.0,
                              (20.0, 30.0))))
            jobs.append(((p, "floor", seat), (ts[(p, "sine")][seat + ".floor.acc_z"], 1000.0,
                                              (20.0,))))
    with ProcessPoolExecutor(max_workers=2) as pool:
        peaks = list(pool.map(spectrum_peaks, [j[1] for j in jobs]))
    for (key, _), pk in zip(jobs, peaks):
        if key[1] == "sine":
            p, _, pt, seat = key
            if pt == "head":
                fig[(p, "head_spectrum_peak_" + seat, "sine")] = pk[0]
            fig[(p, "spectrum30", pt, seat)] = pk[1]
        elif key[1] == "floor":
            fig[(key[0], "floor_peak", key[2])] = pk[0]
        else:
            fig[key] = pk[0]
    for p in PRESETS:
        for seat in SEATS:
            for pt in ("head", "chest", "thigh"):
                for model in ("own", "fe"):
                    f30 = fig[(p, "spectrum30", pt, seat)]
                    fig[(p, "%s_peak_%s_%s" % (model, pt, seat))] = f30[1]
                    fig[(p, "%s_peak_freq_%s_%s" % (model, pt, seat))] = f30[0]
        fig[(p, "seat_spectrum_peak_freq")] = fig[(p, "floor_peak", "front_passenger")][0]
    stht = read_columns(b.occupant_response_csv())
    stht_peak = max(zip(stht["frequency_hz"], stht["stht_magnitude"]), key=lambda fa: fa[1])
    vmodes = {p: [x["frequency_hz"] for x in b.modes(p)["modes"]] for p in PRESETS}

    def nearest_mode(p, f):
        return min(vmodes[p], key=lambda x: abs(x - f))
    for key in order:
        if key[0] != "text":
            continue
        r, c = key[1], key[2]
        if r.startswith("head_spectrum"):
            road = c.split("_")[0]
            vv = {p: fig[(p, r, road)] for p in PRESETS}
            rows.append({"cell": "%s, %s" % (r.replace("_", " "), road),
                         "study": sv[key]["value"], "unit": sv[key]["unit"].replace("^2", "²"),
                         "verb": vv["source-appendix"][1], "county": vv["county29"][1],
                         "why": "busride: largest 2·abs(X(f))/N below 20 Hz, at %s Hz (verbatim) "
                                "and %s Hz (county29); the study does not define its "
                                "amplitude" % (g4(vv["source-appendix"][0]),
                                               g4(vv["county29"][0]))})
            continue
        unit = sv[key]["unit"].replace("^2", "²")
        if r.startswith(("own_peak", "fe_peak")):
            freq = "_freq_" in r
            seat = "row3" if r.endswith("row3") else "front_passenger"
            pt = r.split("_")[-2] if seat == "row3" else r.split("_")[-3]
            why = ("busride's largest %s amplitude (2·abs(X(f))/N) up to 30 Hz lies at the "
                   "excitation, v/λ = %s Hz (note T4)" % (pt, g4(f_sine)))
            if r.startswith("fe_"):
                why = "the study's FE model; busride has one model, the same as above (note T4)"
            rows.append({"cell": "%s, %s" % (r.replace("_", " "), c.split("_")[0]),
                         "study": sv[key]["value"], "unit": unit,
                         "verb": fig[("source-appendix", r)], "county": fig[("county29", r)],
                         "why": why})
            continue
        if r == "seat_spectrum_peak_freq" or r.startswith("initial_peak"):
            why = ("the floor's spectrum peaks at the excitation v/λ (note T4)"
                   if r == "seat_spectrum_peak_freq" else
                   "busride: largest abs(acceleration); the tyre (verbatim), the bump under "
                   "the left wheels (county29)")
            rows.append({"cell": "%s, %s" % (r.replace("_", " "), c.split("_")[0]),
                         "study": sv[key]["value"], "unit": unit,
                         "verb": fig[("source-appendix", r)], "county": fig[("county29", r)],
                         "why": why})
            continue
        rows.append({"cell": "%s, %s" % (r.replace("_", " "), c.split("_")[0]),
                     "study": sv[key]["value"], "unit": unit,
                     "verb": fig[("source-appendix", r)], "county": fig[("county29", r)],
                     "why": {"body_heave_peak": "sine amplitude not stated; tyre (note T1)",
                             "body_acc_peak": "inconsistent with the 20 mm (note T1)",
                             "seat_disp_min": "tyre; bump under the left wheels (note T2)",
                             "seat_disp_max": "tyre (note T2)",
                             "seat_vel_min": "cannot go with ±4.7 mm (note T2)",
                             "seat_vel_max": "cannot go with ±4.7 mm (note T2)",
                             "chest_rms": "9.81 m/s² left in the signal (note T3)"}[r]})
    rep.table(rows)
    hp, ap_ = S("text", "body_heave_peak", "sine_40kmh") / 1000, S("text", "body_acc_peak",
                                                                     "sine_40kmh")
    f_impl = math.sqrt(ap_ / hp) / (2 * math.pi)
    rep.add(
        "Note T1. For a steady sine the peak acceleration is (2πf)² × the peak displacement. "
        "The study's 20 mm and 7 m/s² for the same body in the same run need f = √(7/0.020)/2π "
        "= %s Hz, i.e. λ = v/f = %s m at 40 km/h, not busride's assumed 5 m (%s Hz, where "
        "20 mm would go with %s m/s²). busride's county29 body moves %s mm with A = 20 mm; "
        "A = %s mm would give the study's 20 mm (linear). The verbatim body barely follows the "
        "road: the tyre's free-mass response above (%s m/s²)." % (
            g4(f_impl), g4(V40 / f_impl), g4(f_sine), g4((2 * math.pi * f_sine) ** 2 * hp),
            g4(fig[("county29", "body_heave_peak")]),
            g4(20 * 20 / fig[("county29", "body_heave_peak")]), g4(tyre_acc)))
    rep.add()
    zmax = S("text", "seat_disp_min", "pulse_40kmh") / 1000
    vmax = S("text", "seat_vel_min", "pulse_40kmh")
    rep.add(
        "Note T2. The study's seat (floor at the seat, eq. 3.7) moves −4.7…+4.5 mm at "
        "−4.5…+4.3 m/s. A motion of amplitude z and velocity v has a frequency of v/(2πz) = "
        "%s Hz, far above the 0-10 Hz where the study finds the seats' motion (§3.2.4); with "
        "the velocity in mm/s (or the displacement in m) it would be %s Hz. One of the two "
        "units is wrong, and the figure does not follow from its inputs. busride's county29 floor on the 60 mm left-wheel "
        "bump: %s…%s mm, %s…%s m/s." % (
            g4(vmax / (2 * math.pi * zmax)), g4(vmax / 1000 / (2 * math.pi * zmax)),
            g4(fig[("county29", "seat_disp_min")]),
            g4(fig[("county29", "seat_disp_max")]), g4(fig[("county29", "seat_vel_min")]),
            g4(fig[("county29", "seat_vel_max")])))
    rep.add()
    cr = S("text", "chest_rms", "pulse_40kmh")
    rep.add(
        "Note T3. %s m/s² is %s× the chest r.m.s. of the same case in table 3.4 (%s) and "
        "%s g. No dynamic response of a 60 mm bump gives it (busride's county29: %s m/s²). "
        "A record that holds the static −9.81 m/s² for a fraction p of its length and little "
        "else has an r.m.s. of 9.81·√p, and p = (%s/9.81)² = %s: the study's own remark that "
        "its curves start at g (§3.4.2.1 a) and only then \"overcome gravity\" fits such a "
        "record. busride's accelerations are about static equilibrium." % (
            g4(cr), g4(cr / S("3.4", "pulse", "chest")), g4(S("3.4", "pulse", "chest")),
            g4(cr / G), g4(fig[("county29", "chest_rms")]), g4(cr), g4((cr / G) ** 2)))
    rep.add()
    own_f = sorted({S("text", "own_peak_freq_%s_%s" % (pt, seat), "sine_40kmh")
                    for pt in ("head", "chest", "thigh") for seat in SEATS})
    rep.add(
        "Note T4. On the sine road the steady response of a linear model is at the excitation, "
        "v/λ = %s Hz with busride's λ = 5 m, and that is where busride's spectra peak. The "
        "study's own model peaks at %s Hz on the same road. Were that the excitation, it would "
        "need λ = v/f = %s m (the study gives no λ); as a resonance, busride finds none there: the "
        "vehicle modes nearest 14 Hz are at %s Hz (county29) and %s Hz (verbatim), and "
        "source-4dof's seat-to-head transmissibility peaks at %s Hz (%s; `busride "
        "occupant-response`). Its seat spectrum's %s Hz peak (fig. 3.7) is likewise no mode of "
        "either vehicle (nearest: %s Hz county29, %s Hz verbatim). The study's FE model is a "
        "different model (its §3.5), so busride's values are set against both." % (
            g4(f_sine), "-".join(g4(f) for f in (own_f[0], own_f[-1])),
            "-".join(g4(V40 / f) for f in (own_f[-1], own_f[0])),
            g4(nearest_mode("county29", 14)), g4(nearest_mode("source-appendix", 14)),
            g4(stht_peak[0]), g4(stht_peak[1]),
            g4(S("text", "seat_spectrum_peak_freq", "sine_40kmh")),
            g4(nearest_mode("county29", S("text", "seat_spectrum_peak_freq", "sine_40kmh"))),
            g4(nearest_mode("source-appendix",
                            S("text", "seat_spectrum_peak_freq", "sine_40kmh")))))
    rep.add()

    def within(i, lo, hi):
        return sum(1 for c in rep.compared if lo <= c[i] / c[0] <= hi)

    def median_ratio(i):
        rs = sorted(abs(c[i] / c[0]) for c in rep.compared)
        return rs[len(rs) // 2]
    n = len(rep.compared)
    summary = [
        "## How far busride reproduces the study",
        "",
        "Of the study's %d values, busride computes %d magnitudes (the "
        "others are the study's differences between its own two models, its R² against "
        "frequency, the frequencies of its spectral peaks, and the measured side of table "
        "4.4). Within a factor of 2 "
        "of the study: %d with the verbatim vehicle and %d with county29 (within ±20 %%: %d and "
        "%d); the median of busride ÷ study is %s (verbatim) and %s (county29). The notes under "
        "each table compute why: the appendix's tyres let almost no road motion reach the body; "
        "the study leaves the amplitudes of its sine and random roads and of its frequency sweep "
        "open, and of the amplitudes that reproduce its figures only these are plausible: %s; "
        "its ISO 8608 synthesis drops a square root; its r.m.s. values "
        "are unweighted, taken over a 10 s window that mostly holds no event, and carry a part "
        "the ISO weighting does not see, consistent with the 9.81 m/s² its curves start from; "
        "and several printed figures contradict each other (tables 3.3 and 4.4, the seat's "
        "displacement against its velocity, the body's displacement against its acceleration)."
        % (len(order), n, within(1, 0.5, 2), within(2, 0.5, 2), within(1, 0.8, 1.25),
           within(2, 0.8, 1.25), g4(median_ratio(1)), g4(median_ratio(2)),
           "; ".join("%s, %s (%s %s)" % (c["what"].split(" for ")[0], c["preset"],
                                          g4(c["value"] * 1000), "mm")
                     for c in cal_rows if c["plaus"].startswith("plausible")) or "none"),
        ""]
    rep.parts[summary_at:summary_at] = summary
    if rep.rows != len(order):
        fail("the report has %d rows for the study's %d values" % (rep.rows, len(order)))
    try:
        with open(a.out, "w", encoding="utf-8") as f:
            f.write(rep.text())
    except OSError as e:
        fail("cannot write %s: %s" % (a.out, e))


if __name__ == "__main__":
    main()
