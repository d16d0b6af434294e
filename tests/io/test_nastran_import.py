"""Mapping Nastran results to acs data: units, normalisation, masses, interface, selection."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest
from scipy.linalg import subspace_angles

from acs.errors import AcsInputError, DataFileError
from acs.io.nastran import (
    EigenvalueTable,
    Eigenvectors,
    ImportOptions,
    ResultKey,
    UnitSystem,
    bulk_from_lines,
    import_nastran,
    read_f06,
    read_op2,
)
from acs.io.nastran.mapping import nodal_modes
from acs.io.nodal import read_nodal_npz, write_nodal_npz

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data" / "nastran"
pytestmark = pytest.mark.skipif(
    not DATA.is_dir(), reason=f"Nastran test data not found at {DATA} (shared/ beside the repo)"
)
BEAM = DATA / "pynastran_beam_modes"
SATK = DATA / "pynastran_satk_rod_tipmass"
MISAMS = DATA / "misams_meffmass" / "SOL103_free_MSC.f06"
SU2 = DATA / "su2_pitch_plunge_pch"
IN_LBF_S = ImportOptions(units="in-lbf-s")
#: The lumped node masses reproduce the printed generalised masses (7 digits) to ~2e-7.
MODAL_MASS_ATOL = 1e-6
#: README MEFFMASS values: 7 significant digits; the op2 eigenvectors are float32 (6e-8).
README_RTOL = 1e-6


@pytest.fixture(scope="module")
def beam():
    return import_nastran([BEAM / "beam_modes.f06", BEAM / "beam_modes.dat"], IN_LBF_S)


@pytest.fixture(scope="module")
def satk():
    return import_nastran([SATK / "pn_mwe_s-solution_1.op2", SATK / "pn_mwe_s-solution_1.dat"])


def test_frequencies_equal_printed(beam):
    table = read_f06(BEAM / "beam_modes.f06").eigenvalues[ResultKey(0, 1)]
    # Omega = 2 pi f exactly; the round trip through 2 pi costs at most an ulp or two.
    np.testing.assert_allclose(beam.modes.Omega / (2 * np.pi), table.cycles, rtol=1e-15)
    assert beam.summary.nastran_modes.tolist() == list(range(1, 11))
    assert beam.summary.frequencies_hz.tolist() == pytest.approx(table.cycles.tolist(), rel=1e-15)


def test_beam_in_si(beam):
    """in-lbf-s -> SI: 1 in = 0.0254 m, 1 lbf s^2/in = 4.4482216152605/0.0254 kg."""
    mu = 4.4482216152605 / 0.0254
    m = beam.modes
    assert m.node_ids.tolist() == list(range(1, 13))
    np.testing.assert_allclose(m.r[10], [0.254, 0, 0], rtol=1e-15)
    assert m.m.sum() == pytest.approx(0.026105135171385 * mu, rel=1e-12)
    assert beam.summary.total_mass_kg == pytest.approx(4.571714, rel=1e-6)
    np.testing.assert_allclose(
        beam.summary.centre_of_mass_m, [5.49607098 * 0.0254, 0, 0], rtol=1e-8
    )
    # Mass normalisation by the printed generalised mass: phi = Phi / sqrt(M_u m_gen).
    gm = read_f06(BEAM / "beam_modes.f06").eigenvalues[ResultKey(0, 1)].generalised_mass
    assert m.phi_t[10, 0, 5] == pytest.approx(1.0 / np.sqrt(gm[5] * mu), rel=1e-15)
    assert m.phi_r[10, 0, 4] == pytest.approx(1.0 / np.sqrt(gm[4] * mu) / 0.0254, rel=1e-15)
    np.testing.assert_allclose(m.modal_mass(), np.eye(10), atol=MODAL_MASS_ATOL)
    # Tip rotary inertia: CONM2 I11 + half the CBEAM's rho (I1 + I2) L (torsion).
    j_tip = 2.59e-3 + 0.5 * 7.4851e-4 * (np.pi / 2) * 1.0
    assert m.j is not None and m.j[10, 0, 0] == pytest.approx(j_tip * mu * 0.0254**2, rel=1e-12)
    assert m.j[10, 1, 1] == pytest.approx(2.59e-3 * mu * 0.0254**2, rel=1e-12)
    assert np.all(m.zeta == 0.005)


def test_beam_msc_and_nx_give_the_same_appendage(beam):
    msc = import_nastran([BEAM / "msc2005" / "beam_modes.f06", BEAM / "beam_modes.dat"], IN_LBF_S)
    np.testing.assert_allclose(msc.modes.m, beam.modes.m, rtol=1e-15)
    np.testing.assert_allclose(msc.modes.modal_mass(), np.eye(10), atol=MODAL_MASS_ATOL)
    # Both shapes in consistent units (m and rad * 0.0254 m/in), so torsion mode 5 counts.
    a = np.concatenate([msc.modes.phi_t, msc.modes.phi_r * 0.0254], axis=1).reshape(-1, 10)
    b = np.concatenate([beam.modes.phi_t, beam.modes.phi_r * 0.0254], axis=1).reshape(-1, 10)
    for k in (4, 5):  # non-repeated: equal after mass normalisation
        np.testing.assert_allclose(a[:, k], b[:, k], rtol=0, atol=1e-6 * np.abs(a[:, k]).max())
    for pair in ([0, 1], [2, 3], [6, 7], [8, 9]):
        assert np.max(subspace_angles(a[:, pair], b[:, pair])) < 1e-6


def test_warnings(beam):
    w = "\n".join(beam.summary.warnings)
    assert "modes 1 and 2 are repeated" in w and "modes 9 and 10 are repeated" in w
    assert "grids [12] have all-zero eigenvectors ([12] not connected" in w
    assert "bar bending rotary inertia left out" in w
    assert beam.summary.interface_grid == 1


def test_satk_effective_masses_reproduce_meffmass(satk):
    """Deck masses + op2 eigenvectors -> the solver's MEFFMASS (README §1)."""
    m = satk.modes
    np.testing.assert_allclose(m.modal_mass(), np.eye(3), atol=MODAL_MASS_ATOL)
    L_t = np.einsum("i,iak->ak", m.m, m.phi_t)
    L_r = np.einsum("i,iak->ak", m.m, np.cross(m.r[:, :, None], m.phi_t, axis=1))
    L_r = L_r + np.einsum("iab,ibk->ak", m.j, m.phi_r)
    L = np.vstack([L_t, L_r * 1e3])  # rotations in kg^0.5 mm, as the solver prints them
    meff = read_op2(SATK / "pn_mwe_s-solution_1.op2").effective_mass[ResultKey(0, 3)]
    scale = np.abs(meff.participation).max(axis=0)  # per direction (R1 is all zero)
    scale[scale == 0.0] = 1.0
    np.testing.assert_allclose(L.T / scale, meff.participation / scale, rtol=0, atol=README_RTOL)
    eff = L**2  # m_gen = 1
    np.testing.assert_allclose(eff[0, 2], 5.056303, rtol=README_RTOL)
    np.testing.assert_allclose(eff[1, :2] + eff[2, :2], [5.043891, 5.043891], rtol=README_RTOL)
    np.testing.assert_allclose(eff[[1, 2], 0], [0.07076698, 4.973124], rtol=README_RTOL)
    np.testing.assert_allclose(eff[[4, 5], 0], [49570.41, 705.3813], rtol=README_RTOL)
    np.testing.assert_allclose(eff.sum(axis=1)[[0, 4]], [5.056303, 50275.80], rtol=README_RTOL)
    # Summary fractions use the A-set rigid-body mass (interface grid left out) = EFMFACS.
    frac = satk.summary.effective_mass_fraction
    np.testing.assert_allclose(frac[2, 0], 0.9959916, rtol=README_RTOL)
    np.testing.assert_allclose(frac[0, [1, 2, 4, 5]], [0.0139397, 0.9796071, 0.9856621, 0.01402586],
                               rtol=1e-5)  # fmt: skip
    assert np.isnan(frac[0, 3])  # no torsional inertia: R1 has no rigid-body mass
    np.testing.assert_allclose(satk.summary.cumulative_fraction[[0, 1, 2, 4, 5]],
                               meff.total_fraction[[0, 1, 2, 4, 5]], rtol=1e-5)  # fmt: skip
    # README: tip grid 3, mode 1 (mm-kg-s: phi in kg^-0.5 is unchanged, rotations per m).
    tip = m.phi_t[m.node_ids == 3][0]
    np.testing.assert_allclose(tip[:, 0], [3.56e-15, -5.285957e-02, 4.431216e-01], rtol=2e-3)
    assert satk.summary.units == "mm-kg-s"  # from PARAM UNITSYS MN-MM


def test_su2_pch_and_f06_import_alike():
    opts = ImportOptions(units="m-kg-s", interface_grid=1000)
    a = import_nastran([SU2 / "modal.pch", SU2 / "modal.f06"], opts)
    b = import_nastran([SU2 / "modal.f06"], opts)
    np.testing.assert_array_equal(a.modes.phi_t, b.modes.phi_t)
    assert a.modes.m.sum() == 162.702 and a.summary.n_nodes == 124
    assert any("interface grid 1000 moves" in w for w in a.summary.warnings)


def test_mode_selection(beam):
    files = [BEAM / "beam_modes.f06", BEAM / "beam_modes.dat"]
    few = import_nastran(files, ImportOptions(units="in-lbf-s", n_modes=3))
    assert few.summary.nastran_modes.tolist() == [1, 2, 3] and few.modes.n_modes == 3
    low = import_nastran(files, ImportOptions(units="in-lbf-s", max_freq_hz=4000.0))
    assert low.summary.nastran_modes.tolist() == [1, 2, 3, 4, 5]
    both = import_nastran(files, ImportOptions(units="in-lbf-s", max_freq_hz=4000.0, n_modes=2))
    assert both.summary.nastran_modes.tolist() == [1, 2]
    np.testing.assert_array_equal(few.modes.phi_t, beam.modes.phi_t[:, :, :3])
    with pytest.raises(DataFileError, match=r"beam_modes.f06:474: no elastic mode left"):
        import_nastran(files, ImportOptions(units="in-lbf-s", max_freq_hz=100.0))


def test_rigid_body_modes_dropped_from_free_free_run(tmp_path):
    """misams is free-free (negative eigenvalues); a deck placing its 20 grids makes it nodal."""
    vec = read_f06(MISAMS).eigenvectors[ResultKey(0, 2)]
    ids = vec.point_id[vec.point_type == "G"]
    deck = tmp_path / "grids.bdf"
    deck.write_text(
        "".join(f"GRID,{g},,{k}.,0.,0.\nCONM2,{g},{g},,1.0\n" for k, g in enumerate(ids))
    )
    imp = import_nastran([MISAMS, deck], ImportOptions(units="m-kg-s", interface_grid=1))
    assert imp.summary.nastran_modes.tolist() == [5, 6, 7, 8, 9, 10]
    w = "\n".join(imp.summary.warnings)
    assert "rigid-body modes dropped" in w and "[1, 2, 3, 4]" in w
    assert "negative eigenvalues: [1, 2, 3]" in w
    assert "interface grid 1 moves" in w
    imp = import_nastran(
        [MISAMS, deck], ImportOptions(units="m-kg-s", interface_grid=1, rigid_body_hz=1.0)
    )
    assert imp.summary.nastran_modes.tolist() == [7, 8, 9, 10]
    assert imp.modes.n_modes == 4 and np.all(np.diff(imp.modes.Omega) > 0)


def test_wtmass_and_distributed_mass(tmp_path):
    deck = tmp_path / "beam.dat"
    text = (BEAM / "beam_modes.dat").read_text()
    deck.write_text(text.replace("PARAM   AUTOSPC YES", "PARAM   AUTOSPC YES\nPARAM   WTMASS  2.0"))
    (tmp_path / "cbar_cbeam.blk").write_text((BEAM / "cbar_cbeam.blk").read_text())
    ref = import_nastran([BEAM / "beam_modes.f06", BEAM / "beam_modes.dat"], IN_LBF_S)
    two = import_nastran([BEAM / "beam_modes.f06", deck], IN_LBF_S)
    np.testing.assert_allclose(two.modes.m, 2.0 * ref.modes.m, rtol=1e-15)
    assert two.summary.wtmass == 2.0
    assert any("modal masses" in w for w in two.summary.warnings)  # the f06 had WTMASS 1
    over = import_nastran(
        [BEAM / "beam_modes.f06", deck], ImportOptions(units="in-lbf-s", wtmass=1.0)
    )
    np.testing.assert_allclose(over.modes.m, ref.modes.m, rtol=1e-15)
    extra = import_nastran(
        [BEAM / "beam_modes.f06", BEAM / "beam_modes.dat"],
        ImportOptions(units="in-lbf-s", distributed_mass_kg=1.1),
    )
    added = extra.modes.m - ref.modes.m
    assert added.sum() == pytest.approx(1.1, rel=1e-12)
    np.testing.assert_allclose(added[:11], 0.1, rtol=1e-12)  # grids 1..11; unconnected 12 gets none
    assert added[11] == 0.0


def test_f06_echo_replaces_the_deck(beam):
    alone = import_nastran([BEAM / "beam_modes.f06"], IN_LBF_S)
    np.testing.assert_array_equal(alone.modes.m, beam.modes.m)
    np.testing.assert_array_equal(alone.modes.r, beam.modes.r)


def test_output_components_in_cd_system_are_turned_to_basic():
    """Grid 2 outputs in CORD2R 5 (local x = basic y): its T1 is a basic y displacement."""
    bulk = bulk_from_lines(
        [
            ("CORD2R  5       0       0.0     0.0     0.0     1.0     0.0     0.0     +", "d", 1),
            ("+       0.0     1.0     0.0", "d", 2),
            ("GRID    1               0.0     0.0     0.0", "d", 3),
            ("GRID    2               1.0     0.0     0.0     5", "d", 4),
            ("CONM2   1       2               1.0", "d", 5),
        ],
        source="d",
    )
    # CORD2R 5: z = basic x, x along basic y, so y = z x x = basic -z... (y = z cross x_c).
    vec = Eigenvectors(
        mode=[1], eigenvalue=[1.0], point_id=[1, 2], point_type=["G", "G"],
        values=[[[0, 0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0, 0.5]]], source="v:1", mode_sources=("v:1",),
    )  # fmt: skip
    table = EigenvalueTable(
        mode=[1], extraction_order=[1], eigenvalue=[1.0], radians=[1.0], cycles=[1 / (2 * np.pi)],
        generalised_mass=[1.0], generalised_stiffness=[1.0], source="t:1", row_sources=("t:1",),
    )  # fmt: skip
    imp = nodal_modes(
        table=table, vectors=vec, bulk=bulk, units=UnitSystem.M_KG_S, wtmass=1.0,
        options=ImportOptions(),
    )  # fmt: skip
    np.testing.assert_allclose(imp.modes.phi_t[1, :, 0], bulk.cd_axes[1] @ [1, 0, 0])
    np.testing.assert_allclose(imp.modes.phi_t[1, :, 0], [0, 1, 0], atol=1e-15)
    np.testing.assert_allclose(imp.modes.phi_r[1, :, 0], bulk.cd_axes[1] @ [0, 0, 0.5])
    assert imp.interface_grid == 1


def test_npz_round_trip_keeps_nastran_frequencies(beam, tmp_path):
    out = tmp_path / "beam.npz"
    write_nodal_npz(out, beam.modes)
    back = read_nodal_npz(out)
    table = read_f06(BEAM / "beam_modes.f06").eigenvalues[ResultKey(0, 1)]
    np.testing.assert_allclose(back.Omega / (2 * np.pi), table.cycles, rtol=1e-15)
    np.testing.assert_array_equal(back.phi_t, beam.modes.phi_t)
    np.testing.assert_allclose(back.modal_mass(), np.eye(10), atol=MODAL_MASS_ATOL)


def test_summary_json_and_text(beam):
    d = json.loads(json.dumps(beam.summary.to_dict()))
    assert d["kind"] == "nodal" and d["units"] == "in-lbf-s" and len(d["frequencies_hz"]) == 10
    assert d["directions"] == ["T1", "T2", "T3", "R1", "R2", "R3"]
    assert len(d["cumulative_effective_mass_fraction"]) == 6
    text = beam.summary.format()
    assert "10 of 10 modes, 12 nodes" in text and "total mass 4.57171 kg" in text


def test_options_from_model_file_table():
    opts = ImportOptions.from_mapping(
        {"units": "mm-kg-s", "interface_grid": 1, "n_modes": 2}, where="sat.toml: boom"
    )
    assert opts.units is UnitSystem.MM_KG_S and opts.n_modes == 2
    with pytest.raises(AcsInputError, match=r"sat.toml: boom: unknown key 'n_mode'.*'n_modes'"):
        ImportOptions.from_mapping({"n_mode": 2}, where="sat.toml: boom")
    with pytest.raises(AcsInputError, match=r"sat.toml: boom: units: unknown units 'mm-kg'"):
        ImportOptions.from_mapping({"units": "mm-kg"}, where="sat.toml: boom")
    with pytest.raises(AcsInputError, match=r"sat.toml: boom: zeta must be in \[0, 1\), got 2"):
        ImportOptions.from_mapping({"zeta": 2}, where="sat.toml: boom")


def test_units_are_required_or_read():
    # the message names the files it is about (issue 12, defect 11)
    with pytest.raises(AcsInputError, match=r"beam_modes\.f06, .*beam_modes\.dat: state the unit"):
        import_nastran([BEAM / "beam_modes.f06", BEAM / "beam_modes.dat"])
    assert UnitSystem.IN_LBF_S.mass_kg == pytest.approx(175.1268352, rel=1e-9)
    assert UnitSystem.MM_T_S.mass_kg == 1000.0 and UnitSystem.MM_T_S.length_m == 1e-3


def test_import_from_model_file_table(tmp_path):
    from acs.io.nastran import import_from_table

    table = {"files": ["beam_modes.f06", "beam_modes.dat"], "units": "in-lbf-s", "n_modes": 2}
    imp = import_from_table(table, base=BEAM, where="sat.toml: appendage 'boom'")
    assert imp.modes.n_modes == 2
    with pytest.raises(AcsInputError, match=r"sat.toml: boom: files must be a non-empty list"):
        import_from_table({"units": "m-kg-s"}, base=BEAM, where="sat.toml: boom")
    with pytest.raises(AcsInputError, match=r"sat.toml: boom: unknown key 'unit'"):
        import_from_table(
            {"files": ["beam_modes.f06"], "unit": "x"}, base=BEAM, where="sat.toml: boom"
        )


def test_gpwg_mass_when_the_deck_has_none(tmp_path):
    """Grids without any mass card: the f06 GPWG total is spread over the structural grids."""
    grids = [t for t in (BEAM / "cbar_cbeam.blk").read_text().splitlines() if t.startswith("GRID")]
    deck = tmp_path / "grids.bdf"
    deck.write_text("\n".join(grids) + "\n")
    imp = import_nastran(
        [BEAM / "beam_modes.f06", deck], ImportOptions(units="in-lbf-s", interface_grid=1)
    )
    mu = UnitSystem.IN_LBF_S.mass_kg
    assert imp.modes.m.sum() == pytest.approx(2.610514e-02 * mu, rel=1e-12)
    assert imp.modes.m[-1] == 0.0  # grid 12 does not move and no element connects it
    assert any("GPWG mass" in w and "spread evenly" in w for w in imp.summary.warnings)
    assert any("modal masses" in w for w in imp.summary.warnings)  # crude, and it says so
