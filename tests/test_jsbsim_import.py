"""The JSBSim importer: tables as JSBSim interpolates, refusal of what it cannot import, mass
properties as JSBSim computes them, and the ``mops trim jsbsim:NAME`` plug-in."""

from __future__ import annotations

import json
import shutil

import casadi as ca
import numpy as np
import pytest
from scipy.interpolate import RegularGridInterpolator

from models.jsbsim.definition import aircraft_file, default_root, load
from models.jsbsim.model import JSBSimModel
from models.jsbsim.tables import table_expression
from models.jsbsim.xmldoc import SLUG, UnsupportedElement, parse
from models.environment.units import FT

ROWS, COLS, LAYERS = [-0.2, 0.0, 0.23, 0.46], [0.0, 0.4, 0.8], [-1.0, 2.0]
rng = np.random.default_rng(28)
DATA = rng.normal(size=(len(LAYERS), len(ROWS), len(COLS)))


def _table_file(tmp_path, dims: int):
    rows = "\n".join(f"{r} " + " ".join(f"{float(v)!r}" for v in DATA[0][i]) for i, r in enumerate(ROWS))
    if dims == 1:
        body = "\n".join(f"{r} {float(DATA[0][i][0])!r}" for i, r in enumerate(ROWS))
        xml = f"<table><independentVar>a</independentVar><tableData>{body}</tableData></table>"
    elif dims == 2:
        xml = (f"<table><independentVar lookup='row'>a</independentVar><independentVar lookup='column'>b</independentVar>"
               f"<tableData>{' '.join(map(str, COLS))}\n{rows}</tableData></table>")
    else:
        layers = ""
        for k, layer in enumerate(LAYERS):
            body = "\n".join(f"{r} " + " ".join(f"{float(v)!r}" for v in DATA[k][i]) for i, r in enumerate(ROWS))
            layers += f"<tableData breakPoint='{layer}'>{' '.join(map(str, COLS))}\n{body}</tableData>"
        xml = (f"<table><independentVar lookup='row'>a</independentVar><independentVar lookup='column'>b</independentVar>"
               f"<independentVar lookup='table'>c</independentVar>{layers}</table>")
    path = tmp_path / "table.xml"
    path.write_text(xml)
    keys = {n: ca.SX.sym(n) for n in "abc"}
    expr = table_expression(parse(path), lambda name, node: keys[name])
    return ca.Function("table", [keys["a"], keys["b"], keys["c"]], [expr])


KEYS = np.column_stack([rng.uniform(-0.5, 0.7, 200), rng.uniform(-0.3, 1.2, 200), rng.uniform(-2.0, 3.0, 200)])


def test_one_dimensional_table_is_linear_with_held_ends(tmp_path):
    f = _table_file(tmp_path, 1)
    got = np.array([float(f(a, 0, 0)) for a in KEYS[:, 0]])
    np.testing.assert_allclose(got, np.interp(KEYS[:, 0], ROWS, DATA[0][:, 0]), rtol=0, atol=1e-14)
    assert float(f(ROWS[1], 0, 0)) == DATA[0][1, 0]  # a breakpoint gives its value


@pytest.mark.parametrize("dims", [2, 3])
def test_two_and_three_dimensional_tables_are_multilinear_with_held_ends(tmp_path, dims):
    f = _table_file(tmp_path, dims)
    clipped = np.column_stack([np.clip(KEYS[:, 0], ROWS[0], ROWS[-1]), np.clip(KEYS[:, 1], COLS[0], COLS[-1]),
                               np.clip(KEYS[:, 2], LAYERS[0], LAYERS[-1])])
    if dims == 2:
        want = RegularGridInterpolator((ROWS, COLS), DATA[0])(clipped[:, :2])
    else:
        want = RegularGridInterpolator((LAYERS, ROWS, COLS), DATA)(clipped[:, [2, 0, 1]])
    got = np.array([float(f(*k)) for k in KEYS])
    np.testing.assert_allclose(got, want, rtol=0, atol=1e-13)


def test_tables_have_the_active_segments_slope(tmp_path):
    a = ca.SX.sym("a")
    f = _table_file(tmp_path, 1)
    slope = ca.Function("slope", [a], [ca.jacobian(f(a, 0, 0), a)])
    seg = np.diff(DATA[0][:, 0]) / np.diff(ROWS)
    assert float(slope(0.1)) == pytest.approx(seg[1], rel=1e-12)
    assert float(slope(0.9)) == 0.0  # held beyond the last breakpoint


def _copy(tmp_path, name: str, old: str, new: str):
    """A copied aircraft folder with ``old`` replaced once by ``new``; returns (file, line of ``new``)."""
    root = tmp_path / "root"
    (root / "aircraft" / name).mkdir(parents=True)
    shutil.copytree(default_root() / "engine", root / "engine")
    text = aircraft_file(name).read_text()
    assert text.count(old) >= 1
    text = text.replace(old, new, 1)
    path = root / "aircraft" / name / f"{name}.xml"
    path.write_text(text)
    return path, text[: text.index(new)].count("\n") + 1, root


def test_an_unsupported_function_element_is_refused_with_file_line_and_element(tmp_path):
    path, line, root = _copy(tmp_path, "737", "<value>-0.6</value>", "<fmod><value>-0.6</value><value>1</value></fmod>")
    with pytest.raises(UnsupportedElement) as err:
        JSBSimModel(load("737", root)).aircraft_function()
    assert (err.value.file, err.value.line, err.value.element) == (str(path), line, "fmod")
    assert f"{path}:{line}: <fmod>" in str(err.value)


def test_an_unknown_property_is_refused(tmp_path):
    path, line, root = _copy(tmp_path, "737", "<property>aero/alpha-rad</property>",
                             "<property>aero/mystery-rad</property>")
    with pytest.raises(UnsupportedElement, match=f"{path}:{line}: <property> reads property 'aero/mystery-rad'"):
        JSBSimModel(load("737", root)).aircraft_function()


def test_cl_squared_read_by_the_lift_is_refused_as_an_algebraic_loop(tmp_path):
    _, line, root = _copy(tmp_path, "737", "<property>fcs/flap-pos-norm</property>\n                    <property>aero/function/kCLge",
                          "<property>aero/cl-squared</property>\n                    <property>aero/function/kCLge")
    with pytest.raises(UnsupportedElement, match=f":{line}: <property> aero/cl-squared .* algebraic loop"):
        JSBSimModel(load("737", root)).aircraft_function()


def test_an_unknown_section_is_refused(tmp_path):
    path, line, root = _copy(tmp_path, "737", "<metrics>", "<buoyant_forces/>\n    <metrics>")
    with pytest.raises(UnsupportedElement, match=f"{path}:{line}: <buoyant_forces>"):
        load("737", root)


@pytest.mark.parametrize("name", ["737", "787-8", "A320", "MD11", "B747", "global5000"])
def test_mass_cg_and_inertia_are_jsbsims(name, tmp_path):
    import jsbsim

    fdm = jsbsim.FGFDMExec(None)
    fdm.set_debug_level(0)
    fdm.set_output_path(str(tmp_path))  # the Global 5000's <output> writes global5000.csv: not into the checkout
    fdm.load_model(name)
    fdm.run_ic()
    d = load(name)
    assert d.mass == pytest.approx(fdm["inertia/mass-slugs"] * SLUG, rel=1e-6)
    for i, a in enumerate("xyz"):
        assert d.cg[i] == pytest.approx(fdm[f"inertia/cg-{a}-in"] * FT / 12, abs=1e-5)
    for (i, j), k in {(0, 0): "ixx", (1, 1): "iyy", (2, 2): "izz", (0, 2): "ixz"}.items():
        assert d.inertia[i, j] == pytest.approx(fdm[f"inertia/{k}-slugs_ft2"] * SLUG * FT**2, rel=1e-6)
    # a unitless <wing_incidence> is in rad, as JSBSim reads it (the Global 5000's "2.00": 2 rad)
    assert d.wing_incidence == pytest.approx(fdm["metrics/iw-rad"], abs=1e-12)


def test_the_model_offers_the_signals_the_laws_read():
    m = JSBSimModel(load("737"))
    assert m.STATE_NAMES[:12] == ("u", "v", "w", "p", "q", "r", "phi", "theta", "psi", "x", "y", "h")
    assert {"Vcas", "Vtas", "Vgnd", "nx", "ny", "nz", "gamma", "chi", "alpha", "h_dot", "thrust1", "thrust2",
            "x_gear", "y_gear", "h_gear", "h_dot_gear"} <= set(m.OUTPUT_NAMES)
    for p in m.PARAMETERS:
        assert p.unit and p.source, p.name


def test_mops_trim_jsbsim_prints_one_json_line(capsys):
    from mops.cli import main

    code = main(["trim", "jsbsim:787-8", "--airspeed", "80", "--gamma", "-3", "--altitude", "300",
                 "--flaps", "1", "--gear", "1", "--json"])
    out = capsys.readouterr().out.strip().splitlines()
    assert code == 0 and len(out) == 1
    values = json.loads(out[0])
    assert values["Vtas"] == pytest.approx(80.0) and values["gamma"] == pytest.approx(np.radians(-3.0))
    assert 0.0 < values["throttle"] < 1.0 and values["throttle"] == values["throttle1"]
    assert values["elevator"] < 0.0 < values["alpha"]  # nose-up elevator (JSBSim's sign) at positive alpha


@pytest.mark.parametrize("name", ["737", "787-8", "A320", "MD11", "B747", "global5000"])
def test_the_data_sheet_lists_every_parameter(name):
    from pathlib import Path

    sheet = (Path(__file__).resolve().parents[1] / "docs" / "models" / f"{name}.md").read_text()
    missing = [p.name for p in JSBSimModel(load(name)).PARAMETERS if f"| `{p.name}` |" not in sheet]
    assert not missing


def test_a_trim_beyond_the_surface_and_throttle_limits_is_refused():
    from models.jsbsim.operating_point import trim_flight
    from models.trim import TrimError

    model = JSBSimModel(load("787-8"))
    assert model.input_limits()["elevator"] == (-0.35, 0.35)  # the file's elevator aerosurface_scale range
    with pytest.raises(TrimError, match=r"throttle1 = .* outside \[0, 1\].*elevator = .* outside \[-0.35, 0.35\]"):
        trim_flight(model, 30.0, 0.0, 300.0)


def test_the_main_gear_point_is_between_the_braked_main_wheels():
    """The A320 declares its engine pods and wing tips as BOGEY contacts off the centreline too (no brakes):
    the main-gear point is the mid point of its LEFT and RIGHT braked wheels, 3.6 m below the structural frame's
    origin (2.7 m below the CG)."""
    model = JSBSimModel(load("A320"))
    assert [(c.name, c.brake_group) for c in model.main_gear] == [("LEFT_MLG", "LEFT"), ("RIGHT_MLG", "RIGHT")]
    p = model.PARAMETERS.vector({})
    zeros = np.zeros(len(model.STATE_NAMES)), np.zeros(len(model.INPUT_NAMES)), np.zeros(3)
    _, y = model.aircraft_function()(*zeros, p, 0.0)
    outputs = dict(zip(model.OUTPUT_NAMES, np.asarray(y).ravel()))
    cg_z = p[model.PARAMETERS.names.index("cg_z")]
    # level attitude, CG at h = 0: the gear point's height is its structural z (142 in below the frame's
    # origin, z up) less the CG's
    assert outputs["h_gear"] == pytest.approx(-142.0 * FT / 12 - cg_z, abs=1e-9)


def test_a_setting_no_chain_of_the_file_reads_says_so_and_changes_nothing():
    """The 737's spoiler command feeds its spoiler chain; the A320 has none: its ``spoiler`` parameter says it has no
    effect, and a trim with it at 1 is the trim with it at 0."""
    from models.jsbsim.operating_point import trim_flight

    models = {n: JSBSimModel(load(n)) for n in ("737", "A320")}
    source = {n: m.PARAMETERS["spoiler"].source for n, m in models.items()}
    assert source["737"].endswith("(settled position of its flight control chain)")
    assert source["A320"].endswith("(no component of the file reads it: no effect on this aircraft)")
    model, symbolic = models["A320"], models["A320"].symbolic_model()
    alphas = [trim_flight(model, 130.0, 0.0, 1500.0, params={"spoiler": s}, symbolic=symbolic)[1].values()["alpha"]
              for s in (0.0, 1.0)]
    assert alphas[0] == alphas[1]


def test_a_surface_limit_is_the_scale_s_range_times_its_gain():
    """The A320's elevator scale maps the command onto -25 to 35 and multiplies by 0.018 (FGGain's order):
    -0.45 to 0.63 rad. An approach at 75 m/s would need -0.59 rad: refused (JSBSim's own trim fails there,
    tests/test_jsbsim_validation.py)."""
    from models.jsbsim.operating_point import trim_flight
    from models.trim import TrimError

    model = JSBSimModel(load("A320"))
    assert model.input_limits()["elevator"] == pytest.approx((-25 * 0.018, 35 * 0.018), abs=1e-15)
    assert model.input_limits()["rudder"] == pytest.approx((-25 * 0.01745, 25 * 0.01745), abs=1e-15)
    with pytest.raises(TrimError, match=r"elevator = -0\.59.* outside \[-0\.45, 0\.63\]"):
        trim_flight(model, 75.0, np.radians(-3.0), 300.0, params={"flaps": 1.0, "gear": 1.0})


def test_a_gain_given_as_a_property_is_refused_with_file_and_line(tmp_path):
    """A gain may name a property (the Global 5000's yaw damper: fcs/yaw-damper-enable), which the importer
    does not follow: on a chain it reads (here the 737's elevator scale) it stops, naming the element."""
    path, line, root = _copy(tmp_path, "737", "<input>fcs/pitch-trim-sum</input>\n                <range>",
                             "<input>fcs/pitch-trim-sum</input>\n<gain>fcs/yaw-damper-enable</gain>\n                <range>")
    with pytest.raises(UnsupportedElement, match=f"{path}:{line + 1}: <gain> a gain given as a property or"):
        JSBSimModel(load("737", root)).input_limits()


def test_a_surface_limit_holds_the_scale_s_own_clip(tmp_path):
    """JSBSim clips a component's output after its gain: a ``<clipto>`` of -1 to 0.2 rad on the 737's elevator scale
    (range -0.3 to 0.3 rad) leaves -0.3 to 0.2; a cyclic clip (an angle's wrap) is refused."""
    old = "<input>fcs/pitch-trim-sum</input>\n                <range>"
    clip = "<clipto><min>-1</min><max>0.2</max></clipto><range>"
    _, _, root = _copy(tmp_path, "737", old, old.replace("<range>", clip))
    assert JSBSimModel(load("737", root)).input_limits()["elevator"] == (-0.3, 0.2)
    _, _, root = _copy(tmp_path / "cyclic", "737", old, old.replace("<range>", '<clipto type="cyclic"><min>-1</min>'
                                                                               "<max>1</max></clipto><range>"))
    with pytest.raises(UnsupportedElement, match="a cyclic clip"):
        JSBSimModel(load("737", root)).input_limits()


def test_a_setting_read_negated_is_read_and_a_brake_group_is_case_sensitive(tmp_path):
    """``<input>-fcs/spoiler-cmd-norm</input>`` reads the spoiler command (negated): it has an effect. A brake group
    ``left`` is no group JSBSim knows (it brakes nothing): the main wheels braked on one side only are refused."""
    _, _, root = _copy(tmp_path, "737", "<input>fcs/spoiler-cmd-norm</input>", "<input>-fcs/spoiler-cmd-norm</input>")
    assert JSBSimModel(load("737", root)).PARAMETERS["spoiler"].source.endswith("(settled position of its flight "
                                                                                 "control chain)")
    group = "<brake_group> LEFT </brake_group>"
    _, _, root = _copy(tmp_path / "lower", "A320", group, group.replace("LEFT", "left"))
    with pytest.raises(ValueError, match=r"A320.xml: main wheels braked on one side only \(RIGHT_MLG; brake groups"):
        JSBSimModel(load("A320", root))


def test_an_afterburner_is_refused_and_an_injected_engine_imported_uncommanded(tmp_path):
    """The 747's engines declare water injection, which acts only while its command is set (never, in the
    import: no input sets it); an afterburner would change the thrust at full throttle: refused."""
    assert load("B747").engines  # <injected>1</injected>: imported
    _, _, root = _copy(tmp_path, "B747", "<wingarea", "<wingarea")
    engine = root / "engine" / "GE-CF6-80C2-B1F.xml"
    text = engine.read_text()
    assert text.count("<augmented>         0 </augmented>") == 1
    engine.write_text(text.replace("<augmented>         0 </augmented>", "<augmented>         1 </augmented>"))
    with pytest.raises(UnsupportedElement, match=r"GE-CF6-80C2-B1F.xml:\d+: <augmented> an afterburner is not"):
        load("B747", root)


def test_an_aircraft_from_a_users_folder(tmp_path, capsys):
    """A copied 737 with 10 % more wing area in a folder of one's own trims at a lower alpha."""
    from mops.cli import main

    _, _, root = _copy(tmp_path, "737", "<wingarea unit=\"FT2\"> 1171.00 </wingarea>",
                       "<wingarea unit=\"FT2\"> 1288.10 </wingarea>")
    alphas = []
    for extra in ([], ["--root", str(root)]):
        assert main(["trim", "jsbsim:737", "--airspeed", "80", "--altitude", "300", "--flaps", "1", "--json", *extra]) == 0
        alphas.append(json.loads(capsys.readouterr().out)["alpha"])
    assert alphas[1] < alphas[0] - 0.005


def test_the_compiled_batch_simulator_runs_the_imported_model(tmp_path):
    """The tables' selects compile with the rest of the frame (models.simulation.Simulator, the vectorised
    C code through gcc, with the C library's scalar math per lane: its bit-for-bit mode) and give the
    virtual machine's response to the last bit."""
    from models.jsbsim.operating_point import trim_flight
    from models.jsbsim.response import frame_model, respond
    from models.simulation import Simulator

    model = JSBSimModel(load("737"))
    _, point = trim_flight(model, 72.0, np.radians(-3.0), 300.0, params={"flaps": 1.0, "gear": 1.0})
    inputs = np.tile(point.u, (600, 1))
    inputs[60:180, 0] += 0.02
    inputs[180:300, 0] -= 0.02
    sim = Simulator(frame_model(model), log=["theta", "n2_1"], n_frames=600, cache_dir=tmp_path, math="scalar")
    compiled = sim.run(np.tile(point.x[:, None], (1, 2)), np.tile(point.p[:, None], (1, 2)),
                       np.tile(inputs[None], (2, 1, 1)))
    vm = respond(model, point.x, inputs, point.p)
    assert np.ptp(vm["theta"]) > 0.005  # the doublet moves the pitch attitude by about 0.01 rad
    np.testing.assert_array_equal(compiled.logs["theta"][1, 1:], vm["theta"][:-1])
