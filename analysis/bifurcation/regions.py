"""Regions of the (v, k_beta) plane between the computed curves, named like the paper's Figure 10.

The curves cut a raster of the box into connected pieces (no curve crosses the inside of a
piece, so the dynamics is the same all over it).  One-parameter slices at a few k_beta classify
their own samples (`OneParameterDiagram.region_at`: the attractors, and for no attractor whether
an unstable mode of straight running oscillates); a piece takes the code its samples agree on
(>= 90 % along every slice that crosses it).  A piece that no slice crosses gets a slice of its
own, through its widest row (`pieces_without_samples`, `slice_through`), so every piece is
classified from its own dynamics; cells of a piece whose slices disagree take the code of the
nearest slice sample in the same piece.
"""
from __future__ import annotations

import numpy as np
from scipy import ndimage

from .one_parameter import REGION_NAMES

__all__ = ["RegionGrid", "pieces_without_samples", "slice_through", "classify"]


class RegionGrid:
    """The raster and its pieces for a set of curve polylines."""

    def __init__(self, speeds, k_betas, n_speeds: int, n_k: int, polylines):
        """Raster the box and cut it along the polylines ``[(v array, k array), ...]``."""
        self.v = np.linspace(speeds[0], speeds[1], n_speeds)
        self.k = np.linspace(k_betas[0], k_betas[1], n_k)
        dv, dk = self.v[1] - self.v[0], self.k[1] - self.k[0]
        self.v_edges = np.concatenate([[self.v[0] - dv / 2], 0.5 * (self.v[1:] + self.v[:-1]),
                                       [self.v[-1] + dv / 2]])
        self.k_edges = np.concatenate([[self.k[0] - dk / 2], 0.5 * (self.k[1:] + self.k[:-1]),
                                       [self.k[-1] + dk / 2]])
        self.barrier = np.zeros((n_k, n_speeds), bool)
        for pv, pk in polylines:
            self._draw(np.asarray(pv, float), np.asarray(pk, float), dv, dk)
        self.pieces, self.n_pieces = ndimage.label(~self.barrier)

    def _draw(self, pv, pk, dv, dk) -> None:
        """Mark the cells a polyline passes through."""
        for a in range(len(pv) - 1):
            n = int(max(abs(pv[a + 1] - pv[a]) / dv, abs(pk[a + 1] - pk[a]) / dk) * 2) + 2
            jj = np.round((np.linspace(pv[a], pv[a + 1], n) - self.v[0]) / dv).astype(int)
            ii = np.round((np.linspace(pk[a], pk[a + 1], n) - self.k[0]) / dk).astype(int)
            ok = (jj >= 0) & (jj < len(self.v)) & (ii >= 0) & (ii < len(self.k))
            self.barrier[ii[ok], jj[ok]] = True

    def row(self, k: float) -> int:
        """Raster row of a k_beta value."""
        return int(np.clip(np.round((k - self.k[0]) / (self.k[1] - self.k[0])), 0, len(self.k) - 1))


def pieces_without_samples(grid: RegionGrid, slice_ks, min_cells: int = 20) -> list:
    """Pieces (of at least ``min_cells`` cells) that no slice row crosses, largest first."""
    rows = {grid.row(k) for k in slice_ks}
    sampled = {int(p) for r in rows for p in np.unique(grid.pieces[r]) if p}
    sizes = ndimage.sum(np.ones_like(grid.pieces), grid.pieces, index=np.arange(1, grid.n_pieces + 1))
    out = [p for p in range(1, grid.n_pieces + 1) if p not in sampled and sizes[p - 1] >= min_cells]
    return sorted(out, key=lambda p: -sizes[p - 1])


def slice_through(grid: RegionGrid, piece: int) -> float:
    """k_beta of the row where ``piece`` is widest."""
    widths = np.sum(grid.pieces == piece, axis=1)
    return float(grid.k[int(np.argmax(widths))])


def _slice_codes(slices, v):
    """Region codes of every slice at the raster speeds, and the legend of extra codes."""
    legend, extra = dict(REGION_NAMES), {}
    codes = np.zeros((len(slices), len(v)), int)
    for i, s in enumerate(slices):
        for j, vj in enumerate(v):
            code, name = s.region_at(float(vj))
            if code == 0:
                code = extra.setdefault(name, 7 + len(extra))
            codes[i, j] = code
    for name, code in extra.items():
        legend[code] = name
    return codes, legend


def _labels(codes, grid) -> list:
    """One label position per connected region (at its most central cell)."""
    labels = []
    n_k, n_v = codes.shape
    for code in np.unique(codes):
        lab, n = ndimage.label(codes == code)
        for comp in range(1, n + 1):
            ii, jj = np.nonzero(lab == comp)
            if len(ii) < 0.002 * codes.size:
                continue
            best = int(np.argmin(((ii - ii.mean()) / n_k) ** 2 + ((jj - jj.mean()) / n_v) ** 2))
            labels.append({"code": int(code), "speed_m_s": float(grid.v[jj[best]]),
                           "k_beta": float(grid.k[ii[best]]), "cells": int(len(ii))})
    return labels


def _agreed_code(slice_codes, rows, pieces, piece):
    """The code every slice crossing ``piece`` gives to >= 90 % of its samples there, or None.
    Each slice counts on its own: a piece that is not closed (a boundary that cannot be computed,
    e.g. where a torus dies) may hold a narrow band of one code that a long run of another
    slice's samples would outvote."""
    code = None
    for i, r in enumerate(rows):
        s = slice_codes[i, pieces[r] == piece]
        if s.size == 0:
            continue
        vals, counts = np.unique(s, return_counts=True)
        c = int(vals[np.argmax(counts)])
        if counts.max() < 0.9 * s.size or (code is not None and c != code):
            return None
        code = c
    return code


def _nearest_sample(sampled, inside):
    """Per cell, the code of the nearest slice sample of the same piece (``inside``)."""
    seeds = inside & (sampled >= 0)
    _, (bi, bj) = ndimage.distance_transform_edt(~seeds, return_indices=True)
    return sampled[bi, bj]


def classify(grid: RegionGrid, slices) -> dict:
    """Region codes on the raster from the slices' samples (module docstring)."""
    ks = np.array([s.k_beta for s in slices])
    slice_codes, legend = _slice_codes(slices, grid.v)
    nearest = np.argmin(np.abs(grid.k[:, None] - ks[None, :]), axis=1)
    codes = slice_codes[nearest]
    rows = [grid.row(k) for k in ks]
    sampled = np.full(codes.shape, -1)
    for i, r in enumerate(rows):
        sampled[r] = slice_codes[i]
    agreed = 0
    for piece in range(1, grid.n_pieces + 1):
        inside = grid.pieces == piece
        code = _agreed_code(slice_codes, rows, grid.pieces, piece)
        if code is not None:
            codes[inside] = code
            agreed += 1
        elif (inside & (sampled >= 0)).any():
            codes[inside] = _nearest_sample(sampled, inside)[inside]
    if grid.barrier.any() and (~grid.barrier).any():
        _, (bi, bj) = ndimage.distance_transform_edt(grid.barrier, return_indices=True)
        codes = np.where(grid.barrier, codes[bi, bj], codes)
    present = {int(c) for c in np.unique(codes)}
    return {"v": grid.v, "k": grid.k, "v_edges": grid.v_edges, "k_edges": grid.k_edges, "codes": codes,
            "slice_k": ks, "slice_codes": slice_codes, "pieces": int(grid.n_pieces),
            "pieces_classified_by_their_samples": agreed,
            "legend": {c: legend[c] for c in sorted(present)}, "labels": _labels(codes, grid),
            "rule": "pieces of the plane between the computed curves take the code their slice samples "
                    "agree on along every slice crossing them (OneParameterDiagram.region_at), else each cell "
                    "the code of the nearest sample in its piece; every piece of 20 cells or more is "
                    "crossed by a slice"}
