"""The pipeline end to end with the real engines (real snakemake, yade, liggghts).

Each test runs in a copy of the repository's workflow files, on config/tiny.yaml.
"""
import json
import os
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
SNAKEMAKE = str(Path(sys.executable).parent / "snakemake")
pytestmark = pytest.mark.skipif(not (shutil.which("yade") and shutil.which("liggghts")),
                                reason="yade and liggghts binaries are needed (bash tools/setup.sh)")


def workdir(tmp):
    for name in ("Snakefile", "workflow", "config", "scenes", "yade_scripts", "liggghts_scripts", "engine_rules",
                 "profiles"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp / name)
    return tmp


def smk(cwd, *args, check=True):
    p = subprocess.run([SNAKEMAKE, "--cores", "2", *args], cwd=cwd, capture_output=True, text=True,
                       env={**os.environ, "PYTHONPATH": str(ROOT)})
    if check and p.returncode != 0:
        raise AssertionError(p.stdout[-3000:] + p.stderr[-3000:])
    return p


@pytest.fixture(scope="module")
def tiny(tmp_path_factory):
    wd = workdir(tmp_path_factory.mktemp("pipeline"))
    smk(wd, "--configfile", "config/tiny.yaml", "-q")
    return wd


def test_no_rule_claims_another_studys_outputs(tmp_path):
    """The findings table's dry run (config/paper.yaml) builds its DAG without a traceback: the sweeps'
    rules take only the configured sweeps' names for {study}, so results/studies/findings/table.csv
    and findings.png are the findings rule's alone (they printed an InputFunctionException before)."""
    wd = workdir(tmp_path)
    p = smk(wd, "results/studies/findings/table.csv", "-n", "--configfile", "config/paper.yaml")
    out = p.stdout + p.stderr
    assert "Traceback" not in out and "InputFunctionException" not in out and "rule findings:" in out


def test_lint_is_clean():
    p = subprocess.run([SNAKEMAKE, "--lint"], cwd=ROOT, capture_output=True, text=True)
    assert p.returncode == 0, p.stdout + p.stderr


def test_pipeline_end_to_end_and_report(tiny):
    import pandas as pd
    summary = pd.read_csv(tiny / "results/compare/summary.csv")
    ran = set(zip(summary["scene"], summary["engine"]))
    # every engine where it can express the scene, and only there
    assert ("verification_oblique_sliding", "yade") in ran and ("verification_oblique_sliding", "liggghts") in ran
    assert ("small_fig09_root12_v04", "native") in ran
    assert ("small_fig09_root12_v04", "yade") not in ran and ("verification_two_disks", "liggghts") not in ran
    html = (tiny / "results/compare/summary.html").read_text()
    assert "uses maxwell_tension" in html
    # the speed pair shares one consolidation
    assert len(list((tiny / "results/states").glob("*.npz"))) == 1
    m = pd.read_csv(tiny / "results/compare/verification_oblique_sliding/metrics.csv")
    assert (m["error_vx"] < 5e-3).all() and (m["final_omega_vs_native"].abs() < 1e-2).all()
    # the work-precision table: every engine's sweep, the engines' own stepping time and the process's,
    # first order or better on vy, the spin's plateau named
    fractions = yaml.safe_load((tiny / "config/tiny.yaml").read_text())["studies"]["work_precision"]["fractions"]
    wp = pd.read_csv(tiny / "results/studies/work_precision/table.csv")
    need = {"scene", "engine", "dt", "step_seconds", "process_seconds", "error", "regime", "observed_order"}
    assert need <= set(wp.columns) and set(wp["engine"]) == {"native", "yade", "liggghts"}
    assert (wp["step_seconds"] > 0).all() and (wp["step_seconds"] < wp["process_seconds"]).all()
    vy = wp[wp["measure"] == "vy"]
    assert (vy["observed_order"] > 1.0).all() and len(vy) == 3 * len(fractions)
    omega = wp[(wp["measure"] == "omega") & (wp["regime"] == "plateau")]
    assert len(omega) and omega["plateau_cause"].str.contains("contact-point arm").all()
    smk(tiny, "--configfile", "config/tiny.yaml", "--report", "report.zip")
    names = zipfile.ZipFile(tiny / "report.zip").namelist()
    for f in ("overview.png", "metrics.csv", "summary.html", "work_precision.png", "map.png"):
        assert any(n.endswith(f) for n in names), f


def jobs_of(dry_run_stdout):
    counts, table = {}, False
    for line in dry_run_stdout.splitlines():
        parts = line.split()
        if parts[:2] == ["job", "count"]:
            table = True
            continue
        if table and len(parts) == 2 and parts[1].isdigit():
            if parts[0] == "total":
                break
            counts[parts[0]] = int(parts[1])
    return counts


def test_rerun_one_engine_reruns_exactly_its_jobs_and_what_depends_on_them(tiny):
    dry = smk(tiny, "--configfile", "config/tiny.yaml", "-n", "--forcerun", "run_yade")
    jobs = jobs_of(dry.stdout)
    fractions = yaml.safe_load((tiny / "config/tiny.yaml").read_text())["studies"]["work_precision"]["fractions"]
    assert jobs.get("run_yade") == 1 + len(fractions)       # the scene and its work-precision sweep
    assert "run_native" not in jobs and "run_liggghts" not in jobs and "native_consolidate" not in jobs
    assert {"compare_scene", "work_precision", "summary_table"} <= set(jobs)
    native = tiny / "results/verification_oblique_sliding/native/final.csv"
    yade = tiny / "results/verification_oblique_sliding/yade/final.csv"
    t_native, t_yade = native.stat().st_mtime_ns, yade.stat().st_mtime_ns
    smk(tiny, "--configfile", "config/tiny.yaml", "--forcerun", "run_yade", "-q")
    assert native.stat().st_mtime_ns == t_native and yade.stat().st_mtime_ns > t_yade
    # a config key runs one engine alone
    dry = smk(tiny, "--configfile", "config/tiny.yaml", "--config", "engines=[yade]", "-n", "--forcerun", "run_yade")
    assert "run_native" not in jobs_of(dry.stdout)


def test_a_failing_engine_job_fails_alone(tmp_path):
    wd = workdir(tmp_path)
    bad = yaml.safe_load((ROOT / "scenes/verification/oblique_sliding.yaml").read_text())
    bad["time"]["dt"] = 1e-3                    # far beyond the stable limit
    (wd / "scenes/verification/unstable_dt.yaml").write_text(yaml.safe_dump(bad))
    cfg = yaml.safe_load((wd / "config/tiny.yaml").read_text())
    cfg["scenes"] = ["scenes/verification/oblique_sliding.yaml", "scenes/verification/unstable_dt.yaml"]
    cfg["studies"] = {"work_precision": None, "stability": False, "extreme_cases": False, "bench": False}
    (wd / "config/bad.yaml").write_text(yaml.safe_dump(cfg))
    # without --keep-going the job fails as any snakemake job does, and leaves no result
    p = smk(wd, "--configfile", "config/bad.yaml", check=False)
    assert p.returncode != 0
    assert "exceeds the stable limit" in p.stdout + p.stderr
    assert not (wd / "results/verification_unstable_dt/native/meta.json").exists()
    # with it, the failed run is a row marked failed in the summary and the report, and the
    # workflow still ends non-zero, naming it
    p = smk(wd, "--configfile", "config/bad.yaml", "--keep-going", check=False)
    assert p.returncode != 0
    out = p.stdout + p.stderr
    assert "exceeds the stable limit" in out and "1 run(s) failed" in out
    assert (wd / "results/compare/verification_oblique_sliding/metrics.csv").exists()
    import pandas as pd
    summary = pd.read_csv(wd / "results/compare/summary.csv")
    row = summary[(summary["scene"] == "verification_unstable_dt") & (summary["engine"] == "native")]
    assert list(row["status"]) == ["failed"] and "exceeds the stable limit" in row["message"].iloc[0]
    assert (summary[summary["scene"] == "verification_oblique_sliding"]["status"] == "ok").all()
    assert "did not finish" in (wd / "results/compare/summary.html").read_text()
    smk(wd, "--configfile", "config/bad.yaml", "--report", "report.zip")
    assert any(n.endswith("summary.html") for n in zipfile.ZipFile(wd / "report.zip").namelist())


def test_a_stopped_pipeline_restarted_reruns_exactly_the_unfinished_jobs(tmp_path):
    import signal
    import time
    wd = workdir(tmp_path)
    cfg = yaml.safe_load((wd / "config/tiny.yaml").read_text())
    cfg["studies"] = {"work_precision": None, "stability": False, "extreme_cases": False, "bench": False}
    (wd / "config/stop.yaml").write_text(yaml.safe_dump(cfg))
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    proc = subprocess.Popen([SNAKEMAKE, "--cores", "2", "--configfile", "config/stop.yaml"], cwd=wd, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    def results(ok_only):
        """The engines' result meta.json files (not a native run's staging dir, .native.partial-PID,
        which is renamed away while we look)."""
        found = []
        for p in (wd / "results").glob("*/*/meta.json"):
            try:
                if not p.parent.name.startswith(".") and (not ok_only or '"ok"' in p.read_text()):
                    found.append(p)
            except FileNotFoundError:
                pass
        return found
    done = []
    for _ in range(2400):                      # stop it once some runs are finished, others not
        done = results(ok_only=True)
        if len(done) >= 3:
            break
        time.sleep(0.05)
    os.killpg(proc.pid, signal.SIGTERM)
    proc.wait(timeout=120)
    assert len(done) >= 3
    # what snakemake kept is finished (it removes the outputs of the jobs it stopped)
    done = results(ok_only=False)
    assert done
    stamps = {p: p.stat().st_mtime_ns for p in done}
    dry = smk(wd, "--configfile", "config/stop.yaml", "-n")
    rerun = jobs_of(dry.stdout)
    assert rerun and "all" in rerun
    smk(wd, "--configfile", "config/stop.yaml", "-q")       # the plain command: no --rerun-incomplete needed
    assert {p: p.stat().st_mtime_ns for p in done} == stamps           # finished runs were not redone
    assert (wd / "results/compare/summary.csv").exists() and (wd / "results/compare/runs_ok.txt").exists()
    assert not smk(wd, "--configfile", "config/stop.yaml", "-n").stdout.count("job count")  # nothing left


# a shipped study's whole run (2-3 min of both cores): with -m slow, in the pipeline target
# results/checks/slow_tests.xml; its DAG and its config's mistakes stay in the default run (the dry runs
# below), its summaries' statistics in test_pipeline_lib.py and test_stats.py
@pytest.mark.slow
def test_the_example_study_sweeps_shares_consolidations_and_summarises(tmp_path):
    """config/study_example.yaml as shipped: 3 tip angles x 2 depths x 3 packings on the small root-matted
    scene.  Its summary has one column per varied key, n_seeds and <measure>_mean / _ci95 (the interval
    recomputed here from its table); the variants of one packing share one consolidation (3 states);
    the studies the config does not name (the default's bench, work precision) do not run; and two scene
    files that would share one id are refused with one line naming both."""
    import pandas as pd
    from postprocess.stats import mean_ci
    wd = workdir(tmp_path)
    smk(wd, "--configfile", "config/study_example.yaml", "-q")
    out = wd / "results/studies/tip-depth"
    table, summ = pd.read_csv(out / "table.csv"), pd.read_csv(out / "summary.csv")
    assert len(table) == 18 and set(table["packing"]) == {1, 2, 3}       # seeds 1-3: one generator
    for col in ("blade.tip_angle", "blade.depth", "n_seeds", "mean_draft_mean", "mean_draft_ci95",
                "peak_draft_mean", "links_broken_mean", "links_broken_ci95"):
        assert col in summ.columns
    assert len(summ) == 6 and (summ["n_seeds"] == 3).all()
    row = summ.iloc[0]
    sel = table[(table["blade.tip_angle"] == row["blade.tip_angle"]) & (table["blade.depth"] == row["blade.depth"])]
    m, h, _ = mean_ci(sel["mean_draft"].tolist())
    assert row["mean_draft_mean"] == pytest.approx(m, rel=1e-12) and row["mean_draft_ci95"] == pytest.approx(h, rel=1e-9)
    assert len(list((wd / "results/states").glob("*.npz"))) == 3
    assert all((out / f"{m}.png").stat().st_size > 10_000 for m in ("mean_draft", "peak_draft", "links_broken"))
    assert not (wd / "results/bench").exists() and not (wd / "results/studies/work_precision").exists()
    # each variant against the reference (11.3 deg, 12 mm): paired differences over the packings, Holm
    comp = pd.read_csv(out / "comparison.csv")
    assert len(comp) == 5 * 3 and set(comp["measure"]) == {"mean_draft", "peak_draft", "links_broken"}
    assert (comp["p_holm"] >= comp["p"] - 1e-15).all() and set(comp["verdict"]) <= {"higher", "lower", "inconclusive"}
    c = comp[(comp["measure"] == "mean_draft") & (comp["blade.tip_angle"] == 30.0) & (comp["blade.depth"] == 0.01)].iloc[0]
    ref = table[(table["blade.tip_angle"] == 11.3) & (table["blade.depth"] == 0.012)].set_index("packing")["mean_draft"]
    var = table[(table["blade.tip_angle"] == 30.0) & (table["blade.depth"] == 0.01)].set_index("packing")["mean_draft"]
    m, h, _ = mean_ci((var - ref).tolist())
    assert c["diff_mean"] == pytest.approx(m, rel=1e-12) and c["diff_ci95"] == pytest.approx(h, rel=1e-9)
    # units beside the summary and in every run's meta.json
    units = pd.read_csv(out / "summary.units.csv").set_index("column")["unit"]
    assert units["blade.depth"] == "m" and units["mean_draft_mean"] == "N per 42 mm of depth"
    meta = json.loads((wd / "results" / table["scene"].iloc[0] / "native" / "meta.json").read_text())
    assert meta["units"]["columns"]["blade_fx"] == "N" and meta["units"]["out_of_plane_depth"] == pytest.approx(0.042)
    # the report of the study: asked for without its config, the command that builds it is said
    p = smk(wd, "--report", "report.zip", check=False)
    assert "--report report.zip --configfile config/study_example.yaml" in p.stderr
    smk(wd, "--report", "report.zip", "--configfile", "config/study_example.yaml")
    assert (wd / "report.zip").stat().st_size > 10_000
    # a scene id two files share is refused, naming both
    (wd / "mine/small").mkdir(parents=True)
    shutil.copy(wd / "scenes/small/fig09_root12_v04.yaml", wd / "mine/small/fig09_root12_v04.yaml")
    cfg = yaml.safe_load((wd / "config/tiny.yaml").read_text())
    cfg["scenes"] = ["scenes/small/fig09_root12_v04.yaml", "mine/small/fig09_root12_v04.yaml"]
    (wd / "config/twice.yaml").write_text(yaml.safe_dump(cfg))
    p = smk(wd, "--configfile", "config/twice.yaml", "-n", check=False)
    assert p.returncode == 2 and "Traceback" not in p.stderr and 'File "' not in p.stderr
    assert "scenes/small/fig09_root12_v04.yaml and mine/small/fig09_root12_v04.yaml are both scene" in p.stderr


@pytest.mark.parametrize("change,expect", [
    ({"measures": ["mean_drafts"]}, "'mean_drafts' is not a measure; use some of: mean_draft"),
    ({"vary": {"depth": [0.01]}}, "'depth' is not a dotted scene key (section.key); did you mean blade.depth?"),
    ({"vary": {"materials.roots.kt": [1.0]}}, "materials has no 'roots'; it has: soil, root, wall (closest: root)"),
    ({"vary": {"blade.dept": [0.01]}}, "(closest: depth)"),
    ({"reference": {"blade.depth": 0.02}}, "give one value of each varied key"),
])
def test_a_config_mistake_is_one_line_at_the_dry_run(tmp_path, change, expect):
    """Every name a sweep uses is checked before a rule is built: one line, exit 2, no traceback."""
    wd = workdir(tmp_path)
    cfg = yaml.safe_load((wd / "config/study_example.yaml").read_text())
    cfg["studies"]["sweeps"]["tip-depth"].update(change)
    if "vary" in change:
        cfg["studies"]["sweeps"]["tip-depth"].pop("reference")
    cfg["scenes"] = []                          # a config of studies alone needs no scene list
    (wd / "config/mistake.yaml").write_text(yaml.safe_dump(cfg))
    p = smk(wd, "--configfile", "config/mistake.yaml", "-n", check=False)
    assert p.returncode == 2, p.stderr
    errors = [ln for ln in p.stderr.splitlines() if ln.startswith("error:")]
    assert len(errors) == 1 and expect in errors[0] and "Traceback" not in p.stderr, p.stderr


@pytest.mark.slow          # a shipped study's whole run, as the example study's
def test_the_cut_against_theory_study(tmp_path):
    """config/theory_small.yaml as shipped: two depth sweeps, a lab on each soil, the earthmoving
    equation beside the DEM.  theory.csv has a row per soil and depth with the DEM's mean and interval
    and the theory within its band (joint draws of the lab's readings); the theory's depth exponent is 2 for the
    cohesionless soil (gamma alone) and between 1 and 2 for the linked one; the lab.json of each soil
    is there; the report names the study's figure."""
    import pandas as pd
    wd = workdir(tmp_path)
    smk(wd, "--configfile", "config/theory_small.yaml", "-q")
    out = wd / "results/studies/small-cut-vs-theory"
    t = pd.read_csv(out / "theory.csv")
    assert len(t) == 6 and set(t["sweep"]) == {"small-depth-cohesionless", "small-depth-soil"}
    assert (t["dem_whole_cut_draft"] > 0).all()
    # the DEM's draft is read while the theory's wedge fits in the 40 mm block, from the blade's first
    # touch of the soil on: where it never fits (the window ends before 5 % of the block) or the blade
    # meets no soil in it (a cohesionless block slumps back from its edge), there is no reading, and the
    # row says so
    fits = t["window_end_x"] > 0.05 * 0.04
    read = t["n_seeds"] > 0
    assert (t.loc[~fits, "n_seeds"] == 0).all() and (read <= fits).all()
    assert (t.loc[read, "n_seeds"] == 2).all() and (t.loc[read, "dem_draft"] > 0).all()
    assert t.loc[~read, "dem_draft"].isna().all() and read.sum() >= 3
    assert ((t["theory_low"] <= t["theory_draft"]) & (t["theory_draft"] <= t["theory_high"])).all()
    ex = pd.read_csv(out / "exponents.csv").set_index("sweep")
    assert ex.loc["small-depth-cohesionless", "theory_exponent"] == pytest.approx(2.0, abs=0.02)
    assert 1.0 < ex.loc["small-depth-soil", "theory_exponent"] < 2.0
    for s in ("small-depth-cohesionless", "small-depth-soil"):
        assert (wd / f"results/lab/small-cut-vs-theory/{s}/lab.json").exists()
    assert (out / "draft-vs-depth.png").stat().st_size > 10_000
    print((out / "theory.md").read_text())


CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")


def browse(path, shot=None, budget_ms=20000):
    """Open a local HTML file in headless Chromium: (the DOM after load and scripts, Chromium's log)."""
    base = [CHROMIUM, "--headless=new", "--no-sandbox", "--disable-gpu", "--allow-file-access-from-files",
            f"--virtual-time-budget={budget_ms}", "--enable-logging=stderr", "--v=0"]
    url = path.resolve().as_uri()
    p = subprocess.run(base + ["--dump-dom", url], capture_output=True, text=True, timeout=300)
    if shot is not None:
        subprocess.run(base + [f"--screenshot={shot}", "--window-size=1400,2400", url], capture_output=True,
                       text=True, timeout=300)
    return p.stdout, p.stderr


LOAD_ERRORS = ("ERR_FILE_NOT_FOUND", "ERR_ACCESS_DENIED", "Failed to load resource", "Uncaught")


@pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is needed for the browser test (.ci/run installs it)")
def test_the_report_and_the_summary_in_a_browser(tiny, tmp_path):
    """Headless Chromium opens results/compare/summary.html and the Snakemake report: the summary has one
    styled table per kind of scene with tolerances and pass marks and links to figures that exist; the
    report shows the summary, the scenes' figures and their captions; nothing fails to load.  Screenshots
    stay in the test's tmp directory."""
    summary = tiny / "results/compare/summary.html"
    dom, log = browse(summary, tmp_path / "summary.png")
    for cls in ("kind-verification", "kind-cut", "kind-other"):
        assert f"class=\"{cls}\"" in dom, cls
    assert "class=\"pass\"" in dom and "tolerance" in dom and "uses maxwell_tension" in dom
    import re
    links = re.findall(r'href="([^"]+overview\.png)"', dom)
    assert links and all((summary.parent / h).exists() for h in links), links
    assert not any(e in log for e in LOAD_ERRORS), [line for line in log.splitlines() if any(e in line for e in LOAD_ERRORS)]
    assert (tmp_path / "summary.png").stat().st_size > 10_000
    if not (tiny / "report.zip").exists():
        smk(tiny, "--configfile", "config/tiny.yaml", "--report", "report.zip")
    with zipfile.ZipFile(tiny / "report.zip") as z:
        z.extractall(tmp_path / "report")
    page = next((tmp_path / "report").rglob("report.html"))
    dom, log = browse(page, tmp_path / "report.png")
    for text in ("summary.html", "overview.png", "Agreement metrics", "work_precision.png"):
        assert text in dom, text
    assert not any(e in log for e in LOAD_ERRORS), [line for line in log.splitlines() if any(e in line for e in LOAD_ERRORS)]
    assert (tmp_path / "report.png").stat().st_size > 10_000
