"""Pass `quantize`: realise a ring's weights as integer synapse counts (DYNAP-SE1).

DYNAP-SE1 has no per-synapse weight: a connection's strength is the number of
identical CAM entries (multiplicity) times the core's shared unit weight for
that synapse type (facts 1.1, 6.2). For every post neuron the pass

1. sums the kernel over each pre population: x_pq = sum_{j in q} W_sym[i, j];
2. splits it into an excitatory and an inhibitory part (`sign`: max(x,0) and
   max(-x,0), the fewest CAMs; `local_global`: exc = g_cos max(cos, 0) summed
   the same way, inh = exc - x, i.e. local excitation and broad inhibition;
   where that inh would be negative (g_inh > 0) excitation takes the excess);
3. picks the largest scale s (CAM entries per unit of weight, found on the
   weights scaled to a peak of 1) such that
   round(s exc) + round(s inh), summed over pre populations, fits the budget
   left after the velocity and input slots; the unit weight is 1/s for both
   parts (each realised by its own synapse type's weight bias);
4. spreads a population's count over its M neurons (remainders rotate with the
   post neuron, so every pre neuron carries a similar load).

Velocity connections: for each post neuron and direction (+1 uses W_asym_pos,
-1 uses -W_asym_neg, only excitatory parts, within `velocity.reach` of the post
neuron if the spec sets one), K ranked connections are dealt to
pre populations by the D'Hondt rule on their summed coupling, so the first k
connections approximate the sin profile at any k. Rank r is present while
|k(t)| >= r with the matching sign. The report compares the realised profile
(counts x unit weight) with the ideal one."""
from __future__ import annotations

import functools

import numpy as np

from ...ir import IR, Kernel, Ring
from ...ir.lower import wrap_angle
from .products import Coarsening, KernelFit, Quantisation


def population_sums(w_post_pre: np.ndarray, population: np.ndarray, populations: int) -> np.ndarray:
    """[post neuron, pre population] sums of a [post, pre] matrix."""
    out = np.zeros((w_post_pre.shape[0], populations))
    np.add.at(out.T, population, w_post_pre.T)
    return out


def split_kernel(x: np.ndarray, mode: str, local: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(excitatory, inhibitory) parts, both >= 0, with exc - inh == x."""
    if mode == "sign":
        return np.maximum(x, 0.0), np.maximum(-x, 0.0)
    exc = np.maximum(local, 0.0)
    inh = exc - x
    shift = np.maximum(-inh, 0.0)   # where x exceeds the local part (g_inh > 0), excitation takes the rest
    return exc + shift, inh + shift


def counts_at(scale: float, exc: np.ndarray, inh: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    return np.rint(scale * exc).astype(np.int64), np.rint(scale * inh).astype(np.int64)


def best_scale(exc: np.ndarray, inh: np.ndarray, budget: int) -> float:
    """Largest s with max over post neurons of sum(round(s exc) + round(s inh)) <= budget.

    The row total is non-decreasing in s, so bisection finds the boundary. Call it
    with weights scaled to a peak of 1 (see `normalised`), so s stays finite."""
    total = exc + inh
    row = total.sum(axis=1)
    significant = row > 1e-12 * row.max() if row.size else row > 0
    if budget <= 0 or not np.any(significant):
        return 0.0      # nothing to realise (a kernel of zeros) or no CAM left for it

    def fits(s: float) -> bool:
        c_exc, c_inh = counts_at(s, exc, inh)
        return int((c_exc + c_inh).sum(axis=1).max()) <= budget

    lo, hi = 0.0, (budget + total.shape[1]) / row[significant].min()
    while fits(hi):   # cannot loop for ever: at this hi the largest row already needs > budget entries
        lo, hi = hi, hi * 2
    for _ in range(60):
        mid = (lo + hi) / 2
        lo, hi = (mid, hi) if fits(mid) else (lo, mid)
    return lo


def spread_over_neurons(pop_counts: np.ndarray, population: np.ndarray, neurons_per_population: int) -> np.ndarray:
    """[post, pre neuron] multiplicities: count c of (post i, pre population q) is
    c // M on every neuron of q plus one on c % M of them, starting at the post
    neuron's index within its population."""
    n_post, populations = pop_counts.shape
    m = neurons_per_population
    local_post = np.arange(n_post) % m
    base, extra = np.divmod(pop_counts, m)
    out = np.repeat(base, m, axis=1)
    local_pre = np.tile(np.arange(m), populations)
    # neuron (q, r) gets an extra entry when (r - local_post) mod M < extra[i, q]
    offset = (local_pre[None, :] - local_post[:, None]) % m
    out += offset < np.repeat(extra, m, axis=1)
    return out


def velocity_connections(coupling: np.ndarray, population: np.ndarray, neurons_per_population: int,
                         max_connections: int, direction: int) -> list[tuple[int, int, int, int]]:
    """(post, direction, rank, pre) for ranks 1..K dealt by D'Hondt over pre
    populations' summed excitatory coupling (coupling [post, pre], >= 0 where it excites).
    A post neuron with no excitatory coupling in this direction gets none."""
    populations = int(population.max()) + 1
    strength = population_sums(np.maximum(coupling, 0.0), population, populations)
    m = neurons_per_population
    n_post = coupling.shape[0]
    active = np.flatnonzero(np.any(strength > 1e-12, axis=1))
    given = np.zeros((n_post, populations), dtype=np.int64)
    rows = []
    for rank in range(1, max_connections + 1):
        q = np.argmax(strength[active] / (given[active] + 1), axis=1)
        pre = q * m + (active % m + given[active, q]) % m
        given[active, q] += 1
        rows.append(np.stack([active, np.full_like(active, direction), np.full_like(active, rank), pre], axis=1))
    if not rows:
        return []
    table = np.concatenate(rows)
    return [tuple(r) for r in table[np.lexsort((table[:, 2], table[:, 0]))].tolist()]


def kernel_profile_error(ideal: np.ndarray, realised: np.ndarray) -> dict:
    """Relative RMS error and Pearson correlation of realised vs ideal [post, pre population] kernels."""
    diff = realised - ideal
    norm = float(np.sqrt(np.mean(ideal ** 2)))
    if np.std(ideal) == 0:
        corr = 1.0                      # a flat kernel: any flat realisation has its shape
    elif np.std(realised) == 0:
        corr = 0.0                      # the shape was lost entirely (e.g. no CAM budget left)
    else:
        corr = float(np.corrcoef(ideal.ravel(), realised.ravel())[0, 1])
    return {"relative_rms_error": float(np.sqrt(np.mean(diff ** 2))) / norm if norm else 0.0,
            "correlation": corr, "max_abs_error": float(np.abs(diff).max())}


def within_reach(coupling: np.ndarray, angles: np.ndarray, reach_rad: float | None) -> np.ndarray:
    """The [post, pre] coupling with every pair farther apart than reach_rad set to 0
    (None: the whole sin kernel). A bump moves by what reaches its flanks: coupling far
    ahead of it lands on neurons the bump inhibits below threshold and does nothing."""
    if reach_rad is None:
        return coupling
    distance = np.abs(wrap_angle(angles[:, None] - angles[None, :]))
    return np.where(distance <= reach_rad + 1e-9, coupling, 0.0)


def quantize_ring(ring: Ring, cam_budget: int, max_velocity_connections: int, kernel_split: str = "sign",
                  velocity_reach_rad: float | None = None) -> Ring:
    kernel = ring.require(Kernel, "the quantize pass")
    coarse = ring.require(Coarsening, "the quantize pass")
    population, populations, m = coarse.population, coarse.populations, coarse.neurons_per_population
    x = population_sums(kernel.W_sym, population, populations)
    angles = ring.population.preferred_angle_rad
    local = population_sums(ring.recurrent.g_cos * np.cos(angles[:, None] - angles[None, :]), population, populations)
    exc, inh = split_kernel(x, kernel_split, local)
    peak = max(float(exc.max()), float(inh.max()))
    if peak > 0:
        # Scale to a peak of 1 (any gain, however small, gets a finite CAM scale) and drop
        # the last bits, so mirror-image entries (d and P - d) are equal and round alike:
        # the realised kernel stays symmetric.
        exc, inh = np.round(exc / peak, 12), np.round(inh / peak, 12)
    scale = best_scale(exc, inh, cam_budget)
    c_exc, c_inh = counts_at(scale, exc, inh)
    unit = peak / scale if scale else 0.0
    realised = (c_exc - c_inh) * unit
    ahead = within_reach(kernel.W_asym_pos, angles, velocity_reach_rad)
    behind = within_reach(-kernel.W_asym_neg, angles, velocity_reach_rad)
    velocity = (velocity_connections(ahead, population, m, max_velocity_connections, +1)
                + velocity_connections(behind, population, m, max_velocity_connections, -1))
    # velocity coupling per unit of v (rad/s) that one post neuron receives from ahead-exciting pres
    coupling_per_rad_s = float(population_sums(np.maximum(kernel.W_asym_pos, 0.0), population,
                                               populations).sum(axis=1).max())
    fit = KernelFit(**kernel_profile_error(x, realised), ideal_profile=x[0].tolist(),
                    realised_profile=realised[0].tolist(), exc_counts=c_exc[0].tolist(), inh_counts=c_inh[0].tolist())
    return ring.with_product(Quantisation(
        velocity_coupling_per_rad_s=coupling_per_rad_s,
        count_exc=spread_over_neurons(c_exc, population, m),
        count_inh=spread_over_neurons(c_inh, population, m),
        unit_weight=unit, kernel_split=kernel_split, cam_budget=int(cam_budget),
        velocity_connections=np.array(velocity, dtype=np.int64).reshape(-1, 4),
        kernel_quantization=fit))


def quantize(ir: IR, cam_budget: int, max_velocity_connections: int, kernel_split: str = "sign",
             velocity_reach_rad: float | None = None) -> IR:
    return ir.map_rings(lambda ring: quantize_ring(ring, cam_budget, max_velocity_connections, kernel_split,
                                                   velocity_reach_rad))


def quantize_pass(cam_budget: int, max_velocity_connections: int, kernel_split: str = "sign",
                  velocity_reach_rad: float | None = None):
    return functools.partial(quantize, cam_budget=cam_budget, max_velocity_connections=max_velocity_connections,
                             kernel_split=kernel_split, velocity_reach_rad=velocity_reach_rad)
