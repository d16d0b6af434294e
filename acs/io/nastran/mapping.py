"""Nastran results -> :class:`NodalModes` / :class:`InterfaceModes` (SI, appendage frame).

Conventions (docs/nastran.md):

* the appendage frame has the axes of the Nastran basic system and its origin at the
  interface grid: ``r_i = L (x_i - x_interface)``;
* masses: ``m_SI = M_u * WTMASS * m_deck`` with ``M_u`` the consistent mass unit in kg and
  ``L`` the length unit in m (:class:`UnitSystem`);
* modes are mass-normalised with the printed generalised masses ``m_gen`` (which Nastran
  computes with the full mass matrix, WTMASS included):
  ``phi_t = Phi_T / sqrt(M_u m_gen)`` and ``phi_r = Phi_R / (L sqrt(M_u m_gen))``, so that
  ``phi^T M_SI phi = 1`` (modal coordinate in sqrt(kg) m);
* eigenvector components given in a grid's output system CD are turned into basic unless
  ``PARAM OUGCORD BASIC``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from acs.errors import AcsInputError, DataFileError, ModelError
from acs.io.nastran.bulk import BulkModel
from acs.io.nastran.options import ImportOptions, UnitSystem
from acs.io.nastran.results import (
    EffectiveMassTables,
    EigenvalueTable,
    Eigenvectors,
    MassProperties,
)
from acs.model.spec import InterfaceModes, NodalModes, skew

#: Relative agreement demanded between an eigenvalue printed twice (7 printed digits, or
#: the float32 of an OP2): a real mismatch is far larger.
EIGENVALUE_RTOL = 1e-5
#: Frequencies closer than this (relative) are reported as repeated (7 printed digits).
REPEATED_RTOL = 1e-6
#: Node masses must reproduce the generalised masses to this (relative) or a warning says so.
MODAL_MASS_RTOL = 1e-2


@dataclass(frozen=True, kw_only=True)
class ModeSelection:
    """Modes kept (indices into the table, ascending frequency) and what was dropped."""

    keep: np.ndarray
    rigid: tuple[int, ...]
    above: tuple[int, ...]
    warnings: tuple[str, ...]


def select_modes(
    mode: np.ndarray,
    freq_hz: np.ndarray,
    eigenvalue: np.ndarray,
    options: ImportOptions,
    *,
    where: str,
) -> ModeSelection:
    """Drop rigid-body modes, apply the frequency cut-off, then the mode count."""
    warnings: list[str] = []
    rigid_mask = (eigenvalue <= 0.0) | (freq_hz < options.rigid_body_hz)
    rigid = tuple(int(m) for m in mode[rigid_mask])
    negative = tuple(int(m) for m in mode[eigenvalue < 0.0])
    if rigid:
        warnings.append(
            f"rigid-body modes dropped (eigenvalue <= 0 or below {options.rigid_body_hz} Hz): "
            f"{list(rigid)}"
            + (f"; negative eigenvalues: {list(negative)}" if negative else "")
            + ": a free-free run? acs needs cantilever modes about the interface"
        )
    order = np.argsort(freq_hz, kind="stable")
    order = order[~rigid_mask[order]]
    above: tuple[int, ...] = ()
    if options.max_freq_hz is not None:
        high = freq_hz[order] > options.max_freq_hz
        above = tuple(int(m) for m in mode[order[high]])
        order = order[~high]
    if options.n_modes is not None:
        above = above + tuple(int(m) for m in mode[order[options.n_modes :]])
        order = order[: options.n_modes]
    if order.size == 0:
        raise DataFileError(
            f"no elastic mode left of the {mode.size} in the file (rigid-body: {list(rigid)}, "
            f"above the cut-off: {list(above)})",
            where=where,
        )
    f = freq_hz[order]
    rel = np.diff(f) <= REPEATED_RTOL * np.maximum(f[1:], 1e-300)
    for k in np.flatnonzero(rel):
        warnings.append(
            f"modes {int(mode[order[k]])} and {int(mode[order[k + 1]])} are repeated at "
            f"{f[k]:.7g} Hz: their vectors are one arbitrary basis of the pair's subspace"
        )
    return ModeSelection(keep=order, rigid=rigid, above=above, warnings=tuple(warnings))


def align_eigen(
    table: EigenvalueTable | None, vectors: Eigenvectors
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Eigenvalues, Hz and table rows in eigenvector order; errors on mismatched tables."""
    if table is None:
        lam = vectors.eigenvalue
        if np.any(~np.isfinite(lam)):
            raise DataFileError(
                "eigenvectors without eigenvalues and no eigenvalue table", where=vectors.source
            )
        return lam, np.sqrt(np.abs(lam)) / (2.0 * np.pi), np.arange(lam.size)
    row = {int(m): k for k, m in enumerate(table.mode)}
    missing_vec = sorted(set(row) - {int(m) for m in vectors.mode})
    extra_vec = [int(m) for m in vectors.mode if int(m) not in row]
    if missing_vec or extra_vec:
        raise DataFileError(
            f"mismatched mode counts: the eigenvalue table ({table.source}) lists "
            f"{table.n_modes} modes, the eigenvectors {vectors.n_modes}"
            + (f"; no eigenvector for modes {missing_vec}" if missing_vec else "")
            + (f"; no eigenvalue for modes {extra_vec}" if extra_vec else "")
            + " (truncated file?)",
            where=vectors.mode_sources[-1] if extra_vec else vectors.source,
        )
    rows = np.array([row[int(m)] for m in vectors.mode])
    lam = table.eigenvalue[rows]
    scale = max(float(np.max(np.abs(table.eigenvalue))), 1e-300)
    for k, (a, b) in enumerate(zip(vectors.eigenvalue, lam, strict=True)):
        if np.isfinite(a) and abs(a - b) > EIGENVALUE_RTOL * max(abs(b), 1e-3 * scale):
            raise DataFileError(
                f"mode {int(vectors.mode[k])}: eigenvalue {a:.7g} of the eigenvector does not "
                f"match {b:.7g} in the eigenvalue table ({table.row_sources[rows[k]]})",
                where=vectors.mode_sources[k],
            )
    return lam, table.cycles[rows], rows


def generalised_masses(
    table: EigenvalueTable | None, rows: np.ndarray, bulk: BulkModel | None, where: str
) -> tuple[np.ndarray, list[str]]:
    """Printed generalised masses, or 1 for mass-normalised runs without a table."""
    if table is not None and table.generalised_mass is not None:
        gm = table.generalised_mass[rows]
        bad = np.flatnonzero(~(gm > 0.0))
        if bad.size:
            k = int(rows[bad[0]])
            raise DataFileError(
                f"mode {int(table.mode[k])}: generalised mass must be > 0, got {gm[bad[0]]}",
                where=table.row_sources[k],
            )
        return gm, []
    norms = set(bulk.eigen_norms) if bulk is not None else set()
    if norms and norms != {"MASS"}:
        raise DataFileError(
            f"the modes are normalised by {sorted(norms - {'MASS'})}, so the generalised masses "
            "are needed: give the f06 (or OP2) with the real eigenvalue table",
            where=where,
        )
    note = (
        [] if norms == {"MASS"} else ["no generalised masses given: modes assumed mass-normalised"]
    )
    return np.ones(rows.size), note


def choose_interface(
    grid_ids: np.ndarray, grid_vals: np.ndarray, bulk: BulkModel, options: ImportOptions, where: str
) -> int:
    """The interface grid: the option, else the one connected grid that never moves."""
    known = {int(g) for g in bulk.grid_ids}
    if options.interface_grid is not None:
        gid = options.interface_grid
        if gid not in known and gid not in {int(g) for g in grid_ids}:
            raise DataFileError(
                f"interface grid {gid} does not exist: the eigenvectors have grids "
                f"{_id_list(grid_ids)}",
                where=where,
            )
        return gid
    still = np.all(grid_vals == 0.0, axis=(0, 2))
    zero = [int(g) for g in grid_ids[still]]
    linked = [g for g in zero if g in bulk.connected]
    for cands in (linked, zero):
        if len(cands) == 1:
            return cands[0]
        if cands:
            break
    raise AcsInputError(
        "choose the interface grid (interface_grid / --interface-grid): "
        + (f"grids with zero eigenvectors are {zero}" if zero else "no grid has zero eigenvectors"),
        where=where,
    )


def _id_list(grid_ids: np.ndarray) -> str:
    ids = [int(g) for g in grid_ids]
    return str(ids) if len(ids) <= 12 else f"[{ids[0]}, ..., {ids[-1]}] ({len(ids)} grids)"


@dataclass(frozen=True, kw_only=True)
class NodalImport:
    """The nodal modes plus what the summary reports about them."""

    modes: NodalModes
    nastran_modes: np.ndarray
    interface_grid: int
    interface_position_m: np.ndarray
    warnings: tuple[str, ...]


def nodal_modes(
    *,
    table: EigenvalueTable | None,
    vectors: Eigenvectors,
    bulk: BulkModel,
    units: UnitSystem,
    wtmass: float,
    options: ImportOptions,
    gpwg: MassProperties | None = None,
) -> NodalImport:
    """Build :class:`NodalModes` from eigenvectors, eigenvalues and the deck (see module doc)."""
    lam, freq, rows = align_eigen(table, vectors)
    gm, notes = generalised_masses(table, rows, bulk, vectors.source)
    sel = select_modes(vectors.mode, freq, lam, options, where=vectors.source)
    warnings = list(notes) + list(sel.warnings)
    grid_ids, vals, index = _basic_vectors(vectors, bulk)
    k_rows = np.array([index[int(g)] for g in grid_ids])
    iface = choose_interface(grid_ids, vals, bulk, options, vectors.source)
    x0 = bulk.positions[index[iface]]
    moving = (
        np.any(vals[:, grid_ids == iface, :] != 0.0) if iface in set(grid_ids.tolist()) else False
    )
    if moving:
        warnings.append(f"interface grid {iface} moves in the modes: not cantilever modes about it")
    m_si, j_si = _si_masses(bulk, grid_ids, index, vals, iface, units, wtmass, options, gpwg,
                            warnings)  # fmt: skip
    L, Mu = units.length_m, units.mass_kg
    keep = sel.keep
    scale = 1.0 / np.sqrt(gm[keep] * Mu)
    phi = vals[keep].transpose(1, 2, 0)  # (g, 6, n)
    phi_t = phi[:, :3, :] * scale
    phi_r = phi[:, 3:, :] * (scale / L)
    jb_si = bulk.bending_inertia[k_rows] * wtmass * Mu * L**2
    if _use_bending(options, table, m_si, j_si, jb_si, phi_t, phi_r, warnings):
        j_si = j_si + jb_si
    try:
        modes = NodalModes(
            node_ids=grid_ids,
            r=(bulk.positions[k_rows] - x0) * L,
            m=m_si,
            j=j_si if np.any(j_si != 0.0) else None,
            phi_t=phi_t,
            phi_r=phi_r,
            Omega=2.0 * np.pi * freq[keep],
            zeta=np.full(keep.size, options.zeta),
        )
    except ModelError as exc:
        raise exc.located(vectors.source) from None
    warnings += _checks(modes, vectors, grid_ids, vals, iface, bulk, gpwg, wtmass * Mu)
    return NodalImport(
        modes=modes,
        nastran_modes=vectors.mode[keep],
        interface_grid=iface,
        interface_position_m=x0 * L,
        warnings=tuple(warnings),
    )


def _basic_vectors(vectors: Eigenvectors, bulk: BulkModel) -> tuple[np.ndarray, np.ndarray, dict]:
    """Grid ids, the eigenvector values in basic axes ``(n, g, 6)``, the deck's grid index.

    Every grid of the eigenvectors needs a GRID card; values printed in the grids' output
    systems (no ``PARAM,OUGCORD,BASIC``) are rotated to basic.
    """
    grid_ids, vals = vectors.grids()
    if grid_ids.size == 0:
        raise DataFileError("the eigenvectors have no grid points", where=vectors.source)
    index = bulk.index()
    missing = [int(g) for g in grid_ids if int(g) not in index]
    if missing:
        raise DataFileError(
            f"grids {missing[:10]} of the eigenvectors ({vectors.source}) have no GRID card",
            where=bulk.source,
        )
    ougcord = bulk.param("OUGCORD")
    if ougcord is None or ougcord[0] != "BASIC":
        axes = bulk.cd_axes[np.array([index[int(g)] for g in grid_ids])]  # (g, 3, 3)
        vals = np.concatenate(
            [
                np.einsum("gab,ngb->nga", axes, vals[..., :3]),
                np.einsum("gab,ngb->nga", axes, vals[..., 3:]),
            ],
            axis=2,
        )
    return grid_ids, vals, index


def _si_masses(
    bulk: BulkModel,
    grid_ids: np.ndarray,
    index: dict,
    vals: np.ndarray,
    iface: int,
    units: UnitSystem,
    wtmass: float,
    options: ImportOptions,
    gpwg: MassProperties | None,
    warnings: list[str],
) -> tuple[np.ndarray, np.ndarray]:
    """Lumped node masses and rotary inertias in SI (kg, kg m^2); notes go to ``warnings``.

    ``distributed_mass_kg`` is spread over the structural grids; a deck without masses
    falls back on the GPWG total mass (spread evenly, with a warning), else is refused.
    """
    m, j, mass_notes = _node_masses(bulk, grid_ids, index, vals, iface)
    warnings += mass_notes
    L, Mu = units.length_m, units.mass_kg
    m_si = m * wtmass * Mu
    j_si = j * wtmass * Mu * L**2
    if options.distributed_mass_kg > 0.0:
        structural = _structural(grid_ids, vals, bulk, iface)
        m_si[structural] += options.distributed_mass_kg / np.count_nonzero(structural)
    if not np.any(m_si > 0.0):
        if gpwg is not None and gpwg.total_mass > 0.0:
            structural = _structural(grid_ids, vals, bulk, iface)
            m_si[structural] = gpwg.total_mass * wtmass * Mu / np.count_nonzero(structural)
            warnings.append(
                f"no masses in the bulk data: the GPWG mass ({gpwg.source}) is spread evenly "
                "over the grids (total mass right, distribution crude)"
            )
        else:
            raise DataFileError(
                "no CONM2 or element masses for the grids of the eigenvectors: give the deck "
                "or distributed_mass_kg",
                where=bulk.source,
            )
    return m_si, j_si


def _use_bending(
    options: ImportOptions,
    table: EigenvalueTable | None,
    m_si: np.ndarray,
    j_si: np.ndarray,
    jb_si: np.ndarray,
    phi_t: np.ndarray,
    phi_r: np.ndarray,
    warnings: list[str],
) -> bool:
    """Whether to add the bars' bending rotary inertia ``jb_si``: the option, else (when the
    printed generalised masses allow the comparison) the choice that matches them better."""
    if options.bar_rotary_inertia is not None:
        return options.bar_rotary_inertia
    if not (np.any(jb_si != 0.0) and table is not None and table.generalised_mass is not None):
        return False
    err_without = _modal_mass_error(m_si, j_si, phi_t, phi_r)
    err_with = _modal_mass_error(m_si, j_si + jb_si, phi_t, phi_r)
    use = err_with < err_without
    warnings.append(
        "bar bending rotary inertia "
        + ("included" if use else "left out")
        + f": modal masses then match the printed generalised masses to "
        f"{min(err_with, err_without):.2g} (other choice {max(err_with, err_without):.2g})"
    )
    return use


def _modal_mass_error(m, j, phi_t, phi_r) -> float:
    """Largest deviation of ``phi^T M phi`` from the identity for lumped ``m`` and ``j``."""
    Mq = np.einsum("i,iak,ial->kl", m, phi_t, phi_t) + np.einsum("iak,iab,ibl->kl", phi_r, j, phi_r)
    return float(np.max(np.abs(Mq - np.eye(Mq.shape[0]))))


def _structural(grid_ids: np.ndarray, vals: np.ndarray, bulk: BulkModel, iface: int) -> np.ndarray:
    moves = np.any(vals != 0.0, axis=(0, 2))
    linked = np.array([int(g) in bulk.connected for g in grid_ids])
    return moves | linked | (grid_ids == iface)


def _node_masses(bulk: BulkModel, grid_ids: np.ndarray, index: dict[int, int], vals, iface: int):
    """Deck-unit masses and rotary inertias at the eigenvector grids; notes."""
    notes = [f"{n}: mass of {c} {n} card(s) not included" for n, c in bulk.unsupported_mass.items()]
    notes += list(bulk.notes)
    pos = {int(g): k for k, g in enumerate(grid_ids)}
    k_rows = np.array([index[int(g)] for g in grid_ids])
    m = bulk.element_mass[k_rows].copy()
    j = bulk.element_inertia[k_rows].copy()
    left_out = 0.0
    for cm in bulk.masses:
        k = pos.get(cm.grid)
        if k is None:
            left_out += cm.mass
            continue
        d = cm.offset
        m[k] += cm.mass
        j[k] += cm.inertia + cm.mass * (np.dot(d, d) * np.eye(3) - np.outer(d, d))
        if np.any(d != 0.0):
            notes.append(
                f"CONM2 {cm.eid} ({cm.source}) is offset by {d.tolist()} from grid {cm.grid}: "
                "lumped on the grid (inertia kept, first moment m*d not represented)"
            )
    left_out += float(bulk.element_mass.sum() - bulk.element_mass[k_rows].sum())
    if left_out > 1e-12 * max(float(m.sum()), 1e-300):
        notes.append(
            f"mass {left_out:.6g} (deck units) sits on grids without eigenvectors and is left out"
        )
    return m, j, notes


def _checks(modes, vectors, grid_ids, vals, iface, bulk, gpwg, mass_scale) -> list[str]:
    """Warnings on zero grids, modal masses and the GPWG total."""
    out = []
    zero = [int(g) for g in grid_ids[np.all(vals == 0.0, axis=(0, 2))] if int(g) != iface]
    if zero:
        unlinked = [g for g in zero if g not in bulk.connected]
        out.append(
            f"grids {zero} have all-zero eigenvectors"
            + (f" ({unlinked} not connected to any element)" if unlinked else "")
            + ": unconnected or constrained"
        )
    Mq = modes.modal_mass()
    dev = float(np.max(np.abs(Mq - np.eye(modes.n_modes))))
    if dev > MODAL_MASS_RTOL:
        d = np.diag(Mq)
        out.append(
            f"the node masses give modal masses {d.min():.4g} .. {d.max():.4g} (largest error "
            f"{dev:.3g}) instead of the solver's 1: element mass missing or a coupled mass "
            "matrix; use distributed_mass_kg or check the deck"
        )
    if gpwg is not None:
        total = gpwg.total_mass * mass_scale
        if abs(modes.m.sum() - total) > 1e-3 * total:
            out.append(
                f"node masses total {modes.m.sum():.6g} kg but the {gpwg.kind} ({gpwg.source}) "
                f"gives {total:.6g} kg"
            )
    return out


def interface_modes(
    *,
    meff: EffectiveMassTables,
    table: EigenvalueTable | None,
    units: UnitSystem,
    options: ImportOptions,
    interface_point: np.ndarray,
    reference_point: np.ndarray,
) -> tuple[InterfaceModes, np.ndarray, tuple[str, ...]]:
    """:class:`InterfaceModes` from MEFFMASS participation factors and rigid-body mass.

    ``interface_point`` and ``reference_point`` (the MEFFMASS reference) are basic positions
    in deck units. Returns the modes, the Nastran mode numbers kept and warnings.
    """
    where = meff.source
    if meff.participation is None or meff.rigid_body_mass is None or meff.mode is None:
        raise DataFileError(
            "an interface model needs the MEFFMASS participation factors and the A-set rigid "
            "body mass matrix: request MEFFMASS(PRINT,ALL)=YES (or give the eigenvectors)",
            where=where,
        )
    pf, mode = meff.participation, meff.mode
    if np.any(~np.isfinite(pf)):
        raise DataFileError("the participation factors do not give all six directions", where=where)
    if table is not None:
        row = {int(m): k for k, m in enumerate(table.mode)}
        if sorted(row) != sorted(int(m) for m in mode):
            raise DataFileError(
                f"mismatched mode counts: MEFFMASS lists {mode.size} modes, the eigenvalue table "
                f"({table.source}) {table.n_modes}",
                where=where,
            )
        rows = np.array([row[int(m)] for m in mode])
        lam, freq = table.eigenvalue[rows], table.cycles[rows]
    elif meff.frequency_hz is not None:
        freq = meff.frequency_hz
        lam = (2.0 * np.pi * freq) ** 2
        rows = np.arange(mode.size)
    else:
        raise DataFileError("no frequencies for the MEFFMASS modes", where=where)
    gm, notes = generalised_masses(table, rows, None, where)
    sel = select_modes(mode, freq, lam, options, where=where)
    keep = sel.keep
    L, Mu = units.length_m, units.mass_kg
    root = np.sqrt(gm[keep])[None, :]
    gamma_t = pf[keep, :3].T  # (3, n)
    gamma_r = pf[keep, 3:].T - np.cross(interface_point - reference_point, gamma_t, axis=0)
    M = meff.rigid_body_mass
    mass = float(M[0, 0])
    S_ref = np.array([M[1, 5], M[2, 3], M[0, 4]])
    c_ref = S_ref / mass if mass > 0.0 else np.zeros(3)
    I_c = M[3:, 3:] - mass * _k(c_ref)
    c_p = c_ref - (interface_point - reference_point)
    try:
        modes = InterfaceModes(
            mass=mass * Mu,
            S0=mass * c_p * Mu * L,
            I0=(I_c + mass * _k(c_p)) * Mu * L**2,
            M_q=np.eye(keep.size),
            P_t=gamma_t * root * np.sqrt(Mu),
            P_r=gamma_r * root * np.sqrt(Mu) * L,
            Omega=2.0 * np.pi * freq[keep],
            zeta=np.full(keep.size, options.zeta),
        )
    except ModelError as exc:
        raise exc.located(where) from None
    return modes, mode[keep], tuple(notes) + sel.warnings


def _k(c: np.ndarray) -> np.ndarray:
    """``|c|^2 I - c c^T`` = ``-[c x]^2``: point-mass inertia per unit mass."""
    return -skew(c) @ skew(c)
