#!/usr/bin/env python3
"""Independent 50-digit reference for single-pixel deep composites, written from the definitions
(the accumulated-function definitions) by numerical integration, so deepcut can be checked against it.

Writes tests/vectors/conformance.json; `--check` regenerates it in memory and exits 1 if the
checked-in file differs.
"""

import argparse
import bisect
import json
import math
import struct
import sys
from fractions import Fraction
from pathlib import Path

import mpmath
import mpmath.libmp
from mpmath import mp, mpf

mp.dps = 50
DIGITS = 25
EPS = 2.0**-53
OUT = Path(__file__).resolve().parent.parent / "tests" / "vectors" / "conformance.json"
INF = math.inf

# ---------------------------------------------------------------------------------------------
# f32 inputs: every number is rounded to f32 before use and written so that it parses back to
# the same f32 whether read directly as f32 or as f64 then rounded.


def f32(x):
    """x rounded to the nearest f32 (round to nearest even), as a Python float."""
    return struct.unpack("<f", struct.pack("<f", x))[0]


def _f32_bits(x):
    return struct.unpack("<I", struct.pack("<f", x))[0]


def _f32_of_bits(b):
    return struct.unpack("<f", struct.pack("<I", b))[0]


def f32_text(x):
    """The shortest decimal that is strictly nearer to f32 x than to either f32 neighbour."""
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0:
        return "0"
    sign, ax = ("-", -x) if x < 0 else ("", x)
    bits = _f32_bits(ax)
    exact = Fraction(ax)
    below = Fraction(_f32_of_bits(bits - 1))
    above_f = _f32_of_bits(bits + 1)
    above = None if math.isinf(above_f) else Fraction(above_f)
    for n in range(1, 10):
        s = "%.*g" % (n, ax)
        if f32(float(s)) != ax:
            continue
        d = Fraction(s)
        if abs(d - exact) >= abs(d - below):
            continue
        if above is not None and abs(d - exact) >= abs(d - above):
            continue
        return sign + s
    return sign + repr(ax)


def dec(v):
    """A value as a decimal string with DIGITS significant digits (scientific notation)."""
    v = mpf(v)
    if v == 0:
        return "0"
    return mpmath.libmp.to_str(v._mpf_, DIGITS, strip_zeros=False, min_fixed=0, max_fixed=0)


# ---------------------------------------------------------------------------------------------
# The model. Each sample is a layer with its own accumulated functions v (per alpha lane) and
# c = q·shape, where the shape rises from 0 to 1 over the sample; a point is a step.


class Layer:
    __slots__ = ("z", "zb", "mz", "mzb", "ralphas", "alphas", "colours", "element", "volume",
                 "model")

    def __init__(self, z, zb, alphas, colours, element, model):
        self.z, self.zb = z, zb
        self.volume = zb > z
        self.mz, self.mzb = (mpf(z), mpf(zb)) if self.volume else (None, None)
        self.ralphas = alphas
        self.alphas = [_mp_of(a) for a in alphas]
        self.colours = colours
        self.element = element
        self.model = model


_MP = {}


def _mp_of(x):
    """x (a float or Fraction) as mpf, memoised: long pixels repeat few distinct values."""
    v = _MP.get(x)
    if v is None:
        v = mpf(x.numerator) / x.denominator if isinstance(x, Fraction) else mpf(x)
        _MP[x] = v
    return v


_FR = {}


def _frac(x):
    v = _FR.get(x)
    if v is None:
        v = _FR[x] = Fraction(x)
    return v


def layers_of(inputs, lanes, model):
    """Layers in (input index, stored sample index) order, with their lane alphas as mpf; each
    under its input's model, else `model`."""
    out = []
    for inp in inputs:
        inp_model = inp.get("model", model)
        ch = inp["channels"]
        for row in inp["samples"]:
            assert len(row) == len(ch), ("row width", ch, row)
            d = dict(zip(ch, row))
            z = d["Z"]
            zb = d.get("ZBack", z)
            assert zb >= z, "the corpus holds no Z > ZBack"
            # Exact rationals: f32 values, and the mean of AR, AG, AB for an input without A.
            coloured = [_frac(d[k]) for k in ("AR", "AG", "AB")] if "AR" in d else None
            mono = _frac(d["A"]) if "A" in d else sum(coloured) / 3
            if lanes == 1:
                alphas = [mono]
            else:
                alphas = [mono] + (coloured if coloured else [mono] * 3)
            colours = {c: _mp_of(d.get(c, 0.0)) for c in ("R", "G", "B")}
            out.append(Layer(z, zb, alphas, colours, inp["part"] == "element", inp_model))
    return out


EXACT_GROUP = 64


def midpoint_weights(alphas):
    """∫₀¹ Π_{j≠i} (1 - α_j t) dt for every i (α_j rationals): exactly in integers for small
    groups, by 50-digit quadrature of the product over distinct α for large ones."""
    if len(alphas) > EXACT_GROUP:
        return midpoint_weights_quad(alphas)
    return midpoint_weights_exact(alphas)


def midpoint_weights_quad(alphas):
    counts = {}
    for a in alphas:
        counts[a] = counts.get(a, 0) + 1
    classes = [(_mp_of(a), k) for a, k in sorted(counts.items())]
    cache = {}
    for a, _ in counts.items():
        ma = _mp_of(a)

        def f(t, ma=ma):
            v = mpf(1)
            for b, k in classes:
                v *= (1 - b * t) ** (k - 1 if b == ma else k)
            return v

        val, err = mpmath.quad(f, [0, 1], method="gauss-legendre", error=True)
        assert err <= abs(val) * mpf(10) ** -40 + mpf(10) ** -70, (err, val)
        cache[a] = val
    return [cache[a] for a in alphas]


def midpoint_weights_exact(alphas):
    fr = list(alphas)
    den = 1
    for f in fr:
        den = den * f.denominator // math.gcd(den, f.denominator)
    m = [int(f * den) for f in fr]
    n = len(m)
    # Q(t) = Π (den - m_j t), coefficients low to high.
    q = [1]
    for mj in m:
        nq = [0] * (len(q) + 1)
        for k, c in enumerate(q):
            nq[k] += den * c
            nq[k + 1] -= mj * c
        q = nq
    lc = 1
    for k in range(1, n + 1):
        lc = lc * k // math.gcd(lc, k)
    cache = {}
    out = []
    for mi in m:
        if mi not in cache:
            # R = Q / (den - m_i t), exactly.
            r = []
            prev = 0
            for k in range(n):
                num = q[k] + mi * prev
                assert num % den == 0
                prev = num // den
                r.append(prev)
            assert q[n] == -mi * r[n - 1]
            s = sum(rk * (lc // (k + 1)) for k, rk in enumerate(r))
            cache[mi] = Fraction(s, lc * den ** (n - 1))
        w = cache[mi]
        out.append(mpf(w.numerator) / mpf(w.denominator))
    return out


def log_weights(alphas):
    """OpenEXR's coincident merge as weights of each member's premultiplied values."""
    opaque = [a == 1 for a in alphas]
    if any(opaque):
        n1 = sum(opaque)
        return [mpf(1) / n1 if o else mpf(0) for o in opaque]
    us = [-mpmath.log1p(-a) for a in alphas]
    su = sum(us)
    if su == 0:
        return [mpf(1)] * len(alphas)
    combined = -mpmath.expm1(-su)
    return [(u / a if a != 0 else mpf(1)) * combined / su for u, a in zip(us, alphas)]


def mixed_weights(alphas, models):
    """Coincident thin layers of different models (symmetric policy): the weight of member i
    is ∫₀¹ ρ_i(t) Π_{j≠i} T_j(t) dt, with T = 1 - α t and ρ = 1 for a linear member,
    T = (1 - α)^t and ρ = (u/α)(1 - α)^t (u = -ln(1 - α); ρ = 1 at α = 0) for an exponential
    one; opaque exponential members hold everything at the front and share it."""
    opaque = [m == "exponential" and a == 1 for a, m in zip(alphas, models)]
    if any(opaque):
        n1 = sum(opaque)
        return [mpf(1) / n1 if o else mpf(0) for o in opaque]

    def trans(a, m, t):
        return 1 - a * t if m == "linear" else mpmath.exp(t * mpmath.log1p(-a))

    def density(a, m, t):
        if m == "linear" or a == 0:
            return mpf(1)
        return -mpmath.log1p(-a) / a * mpmath.exp(t * mpmath.log1p(-a))

    out = []
    for i, (ai, mi) in enumerate(zip(alphas, models)):
        def f(t, i=i, ai=ai, mi=mi):
            v = density(ai, mi, t)
            for j, (aj, mj) in enumerate(zip(alphas, models)):
                if j != i:
                    v *= trans(aj, mj, t)
            return v

        val, err = mpmath.quad(f, [0, 1], method="gauss-legendre", error=True)
        assert err <= abs(val) * mpf(10) ** -40 + mpf(10) ** -70, (err, val)
        out.append(val)
    return out


def ordered_weights(alphas):
    """Plain over in member order."""
    out, t = [], mpf(1)
    for a in alphas:
        out.append(t)
        t *= 1 - a
    return out


class Lane:
    """The accumulated functions of every layer for one alpha lane."""

    def __init__(self, layers, lane, model):
        self.layers = layers
        self.lane = lane
        self.model = model
        self.a = [L.alphas[lane] for L in layers]
        self.la = [mpmath.log1p(-self.a[i]) if L.volume and self.a[i] < 1 else None
                   for i, L in enumerate(layers)]
        self.vols = [i for i, L in enumerate(layers) if L.volume]
        pts = sorted((L.z, i) for i, L in enumerate(layers) if not L.volume)
        self.groups = {}
        for z, i in pts:
            self.groups.setdefault(z, []).append(i)
        self.depths = sorted(self.groups)
        cum = [mpf(1)]
        for z in self.depths:
            t = cum[-1]
            for i in self.groups[z]:
                t *= 1 - self.a[i]
            cum.append(t)
        self.cum = cum
        for i in self.vols:
            for k in self.vols:
                if i < k and self.opaque_exp(i) and self.opaque_exp(k):
                    assert layers[i].z != layers[k].z, "two opaque fogs share a front"

    def opaque_exp(self, k):
        return self.layers[k].model == "exponential" and self.a[k] == 1

    def points_before(self, z):
        """Π (1 - α) over points strictly in front of z."""
        return self.cum[bisect.bisect_left(self.depths, z)]

    def points_upto(self, z):
        """Π (1 - α) over points at or in front of z."""
        return self.cum[bisect.bisect_right(self.depths, z)]

    def vol_t(self, k, z):
        """1 - v_k(z) for volume k at a real depth z (continuous; an opaque fog is 1 at Z)."""
        L = self.layers[k]
        if z <= L.z:
            return mpf(1)
        if z >= L.zb:
            return 1 - self.a[k]
        x = (mpf(z) - L.mz) / (L.mzb - L.mz)
        return self.vol_t_local(k, x)

    def vol_t_local(self, k, x):
        a = self.a[k]
        if self.layers[k].model == "linear":
            return 1 - a * x
        if a == 1:
            return mpf(0)
        return mpmath.exp(x * self.la[k])

    def volume_weight(self, j):
        """∫ Π_{k≠j} (1 - v_k) ds_j over volume j, where s_j = c_j/c or v_j/α is its shape."""
        L = self.layers[j]
        a = self.a[j]
        others = [k for k in self.vols if k != j]
        if self.opaque_exp(j):
            # All of it at Z+: weighted by the right limits of the other layers.
            w = self.points_upto(L.z)
            for k in others:
                w *= self.vol_t(k, L.z)
            return w
        cuts = set()
        for k in range(len(self.layers)):
            K = self.layers[k]
            for b in (K.z, K.zb):
                if L.z < b < L.zb:
                    cuts.add(b)
        edges = [L.z] + sorted(cuts) + [L.zb]
        span = L.mzb - L.mz
        if L.model == "linear" or a == 0:
            dens0, rate = 1 / span, None
        else:
            # v_j' / α_j = -ln(1-α)/(α·span) · (1-α)^x
            dens0, rate = -self.la[j] / (a * span), self.la[j]
        total = mpf(0)
        for lo, hi in zip(edges, edges[1:]):
            const = self.points_upto(lo)
            active = []
            for k in others:
                K = self.layers[k]
                if K.zb <= lo:
                    const *= 1 - self.a[k]
                elif K.z >= hi:
                    pass
                else:
                    active.append((k, (mpf(lo) - K.mz) / (K.mzb - K.mz), K.mzb - K.mz))
            if const == 0:
                continue
            mlo, h = mpf(lo), mpf(hi) - mpf(lo)
            xj0 = (mlo - L.mz) / span

            # Linear factors multiply; exponential ones are one exp of their summed exponents.
            linear = [(k, x0, kspan) for k, x0, kspan in active
                      if self.layers[k].model == "linear"]
            expo = [(k, x0, kspan) for k, x0, kspan in active
                    if self.layers[k].model == "exponential"]
            if any(self.a[k] == 1 for k, _, _ in expo):
                continue
            terms = [(x0, h / kspan, self.la[k]) for k, x0, kspan in expo]
            if rate is not None:
                terms.append((xj0, h / span, rate))

            def f(t, linear=linear, terms=terms, h=h):
                v = dens0
                for k, x0, kspan in linear:
                    v *= 1 - self.a[k] * (x0 + t * h / kspan)
                if terms:
                    v *= mpmath.exp(mpmath.fsum((x0 + t * dx) * r for x0, dx, r in terms))
                return v

            # Gauss-Legendre converges fast on these analytic integrands (and agrees with
            # tanh-sinh to every written digit on this corpus).
            val, err = mpmath.quad(f, [0, 1], method="gauss-legendre", error=True)
            assert err <= abs(val) * mpf(10) ** -40 + mpf(10) ** -70, (err, val)
            total += const * val * h
        return total

    def weights(self, policy):
        """The weight of every element layer's step or shape: its share of α and colour."""
        w = [None] * len(self.layers)
        for j in self.vols:
            if self.layers[j].element:
                w[j] = self.volume_weight(j)
        for z in self.depths:
            members = self.groups[z]
            if not any(self.layers[i].element for i in members):
                continue
            front = self.points_before(z)
            for k in self.vols:
                front *= self.vol_t(k, z)
            alphas = [self.a[i] for i in members]
            models = [self.layers[i].model for i in members]
            group_policy = policy
            if policy == "symmetric":
                group_policy = ("mixed" if len(set(models)) > 1
                                else resolve("symmetric", models[0]))
            if len(members) == 1:
                share = [mpf(1)]
            elif group_policy == "mixed":
                share = mixed_weights(alphas, models)
            elif group_policy == "midpoint":
                share = midpoint_weights([self.layers[i].ralphas[self.lane] for i in members])
            elif group_policy == "log":
                share = log_weights(alphas)
            else:
                share = ordered_weights(alphas)
            for i, s in zip(members, share):
                w[i] = front * s
        return w


def resolve(coincidence, model):
    if coincidence == "symmetric":
        return "log" if model == "exponential" else "midpoint"
    return coincidence


def slice_layers(layers, near, far):
    """The layers of what lies in [near, far): points with near <= Z < far; of a volume, the
    piece [lo, hi) inside, by its own accumulated functions: relative to what of the sample
    lies in front, exponential α_p = 1 - (1 - α)^(w/len), linear α_p = α·w/(len - α·off);
    colours follow their lane's alpha (c·α_p/α; c·w/len where α = 0)."""
    out = []
    for L in layers:
        if not L.volume:
            if near <= L.z < far:
                out.append(L)
            continue
        lo, hi = max(L.z, near), min(L.zb, far)
        if lo >= hi:
            continue
        if lo == L.z and hi == L.zb:
            out.append(L)
            continue
        span, off, w = L.mzb - L.mz, mpf(lo) - L.mz, mpf(hi) - mpf(lo)

        def piece(a):
            if L.model == "linear":
                rest = span - a * off
                return mpf(1) if rest <= 0 else min(mpf(1), a * w / rest)
            if a == 1:
                return mpf(1)
            return -mpmath.expm1(w / span * mpmath.log1p(-a))

        alphas = [piece(a) for a in L.alphas]
        lane = {"R": 1, "G": 2, "B": 3} if len(L.alphas) == 4 else {"R": 0, "G": 0, "B": 0}
        colours = {}
        for c, v in L.colours.items():
            a, p = L.alphas[lane[c]], alphas[lane[c]]
            colours[c] = v * (p / a if a > 0 else w / span)
        P = Layer(lo, hi, alphas, colours, L.element, L.model)
        out.append(P)
    return out


def composite(model, coincidence, inputs, depth_slice=None):
    """The flat pixel: R, G, B, A (and AR, AG, AB with coloured alpha) as mpf."""
    coloured = any("AR" in i["channels"] for i in inputs)
    lanes = 4 if coloured else 1
    layers = layers_of(inputs, lanes, model)
    if depth_slice is not None:
        layers = slice_layers(layers, *depth_slice)
    # The symmetric policy resolves per group, by its members' models.
    policy = coincidence
    present = {c for i in inputs if i["part"] == "element" for c in i["channels"]}
    out = {}
    for lane in range(lanes):
        w = Lane(layers, lane, model).weights(policy)
        elems = [i for i, L in enumerate(layers) if L.element]
        alpha = mpmath.fsum(layers[i].alphas[lane] * w[i] for i in elems)
        names = ["R", "G", "B"] if lanes == 1 else [[], ["R"], ["G"], ["B"]][lane]
        for c in (c for c in names if c in present):
            out[c] = mpmath.fsum(layers[i].colours[c] * w[i] for i in elems)
        out[["A", "AR", "AG", "AB"][lane]] = alpha
    order = ["R", "G", "B", "A", "AR", "AG", "AB"]
    return {k: out[k] for k in order if k in out}


# ---------------------------------------------------------------------------------------------
# The corpus.

PT = ["Z", "A", "R", "G", "B"]
VOL = ["Z", "ZBack", "A", "R", "G", "B"]
CPT = ["Z", "A", "AR", "AG", "AB", "R", "G", "B"]
CVOL = ["Z", "ZBack", "A", "AR", "AG", "AB", "R", "G", "B"]

WELL = {"relative": 1e-12, "absolute": 1e-16,
        "reason": "well-conditioned: tens of f64 operations, each within 2^-53, with margin"}
TINY = {"relative": 1e-12, "absolute": 1e-300,
        "reason": "well-conditioned in f64 at any scale: tiny values must keep relative accuracy"}


def sliced(n):
    b = 4.0 * (n + 1) * 2.0**-24
    return {"relative": float("%.3g" % b), "absolute": 1e-30,
            "reason": "a slice stores each of its %d pieces' alpha and colours in f32 (2^-24 "
            "relative each) and the composite moves by at most (n+1)·2^-24 relative; bound "
            "4·(n+1)·2^-24 (the cases keep α ≤ 0.9 or exactly 1, where that holds)" % n}


def growth(n, what):
    b = 4.0 * n * EPS
    return {"relative": float("%.3g" % b), "absolute": 1e-16,
            "reason": "%s: error grows as n·2^-53 for n = %d factors or terms; bound 4·n·2^-53"
            % (what, n)}


def el(rows, ch=PT):
    return {"part": "element", "channels": ch, "samples": rows}


def ho(rows, ch=PT):
    return {"part": "holdout", "channels": ch, "samples": rows}


CASES = []

# Cases where deepcut disagrees with this oracle beyond the bound, the oracle having been
# re-checked against the definitions: name -> what deepcut does wrong.
KNOWN_FAILURES = {}


def case(name, why, model, coincidence, inputs, bound=WELL, expect=None, depth_slice=None):
    CASES.append(dict(name=name, why=why, model=model, coincidence=coincidence, inputs=inputs,
                      depth_slice=depth_slice,
                      bound=bound, expect=expect))


def both(name, why, coincidence, inputs, bound=WELL, depth_slice=None):
    case(name + "_exp", why + " (exponential)", "exponential", coincidence, inputs, bound,
         depth_slice=depth_slice)
    case(name + "_lin", why + " (linear)", "linear", coincidence, inputs, bound,
         depth_slice=depth_slice)


def build():
    E, L = "exponential", "linear"
    # Points.
    case("empty_pixel", "no samples at all: everything is 0", E, "symmetric",
         [el([]), ho([])], expect={"A": 0, "R": 0})
    case("empty_element_with_holdout", "a holdout alone shows nothing", E, "symmetric",
         [el([]), ho([[1.0, 0.5, 0.1, 0.2, 0.3]])], expect={"A": 0})
    case("single_point", "one point flattens to itself", E, "symmetric",
         [el([[1.0, 0.5, 0.25, 0.125, 0.0625]])], expect={"A": 0.5, "R": 0.25})
    case("alpha_one_point", "an opaque point hides everything behind it", E, "symmetric",
         [el([[1.0, 1.0, 0.3, 0.2, 0.1], [2.0, 0.5, 0.5, 0.5, 0.5]]),
          el([[3.0, 0.7, 0.7, 0.1, 0.1]])], expect={"A": 1})
    case("alpha_one_minus_ulp_point", "α = 1 - 2^-24 lets exactly 2^-24 through", E, "symmetric",
         [el([[1.0, 1 - 2.0**-24, 0.5, 0.25, 0.125], [2.0, 1.0, 1.0, 1.0, 1.0]])])
    case("alpha_zero_additive", "α = 0 samples add colour without occluding", E, "symmetric",
         [el([[1.0, 0.0, 0.1, 0.2, 0.3], [2.0, 0.5, 0.4, 0.4, 0.4], [3.0, 0.0, 1.0, 0.5, 0.25]])])
    case("alpha_tiny_1e-30", "α = 1e-30 keeps its relative accuracy", E, "symmetric",
         [el([[1.0, 1e-30, 1e-30, 5e-31, 0.0], [2.0, 1e-30, 2e-30, 0.0, 1e-30]])], bound=TINY)
    case("alpha_denormal_1e-40", "f32 denormal α and colour", E, "symmetric",
         [el([[1.0, 1e-40, 1e-40, 3e-41, 0.0], [2.0, 0.5, 1e-40, 0.25, 0.0]])], bound=TINY)
    case("seed_three_layer_holdout_first", "holdout .5 then surfaces .5, .5: alpha .375 (§3.3)",
         E, "symmetric",
         [ho([[1.0, 0.5, 0.0, 0.0, 0.0]]), el([[2.0, 0.5, 0.5, 0.0, 0.0], [3.0, 0.5, 0.0, 0.5, 0.0]])],
         expect={"A": 0.375})
    case("seed_three_layer_surface_first", "surface, holdout, surface: alpha .625 (§3.3)",
         E, "symmetric",
         [el([[1.0, 0.5, 0.5, 0.0, 0.0], [3.0, 0.5, 0.0, 0.5, 0.0]]), ho([[2.0, 0.5, 0.0, 0.0, 0.0]])],
         expect={"A": 0.625})
    case("unsorted_points", "stored order is not depth order, across two inputs", E, "symmetric",
         [el([[5.0, 0.3, 0.1, 0.2, 0.3], [1.0, 0.2, 0.2, 0.1, 0.0], [3.0, 0.6, 0.0, 0.3, 0.6]]),
          el([[4.0, 0.5, 0.25, 0.25, 0.25], [0.5, 0.1, 0.05, 0.0, 0.1], [2.0, 0.9, 0.8, 0.7, 0.6]])])
    case("z_inf_point_behind", "a point at Z = +inf sits behind every other", E, "symmetric",
         [el([["inf", 0.5, 1.0, 1.0, 1.0], [1.0, 0.25, 0.25, 0.0, 0.0]]),
          ho([[2.0, 0.5, 0.0, 0.0, 0.0]])])
    case("z_inf_coincident_pair", "two points at Z = +inf form a coincident group", L, "symmetric",
         [el([["inf", 0.5, 0.5, 0.0, 0.0]]), el([["inf", 0.25, 0.0, 0.25, 0.0]])])
    case("cutout_points_two_holdouts", "an element cut out by two holdouts", E, "symmetric",
         [el([[1.0, 0.4, 0.4, 0.2, 0.1], [3.0, 0.8, 0.1, 0.5, 0.8]]),
          ho([[2.0, 0.5, 9.0, 9.0, 9.0]]), ho([[0.5, 0.25], [4.0, 1.0]], ["Z", "A"])])
    for part_name, which in (("cut_1_by_2", 0), ("cut_2_by_1", 1), ("merge", None)):
        a = [[1.0, 0.4, 0.4, 0.1, 0.0], [3.0, 0.6, 0.0, 0.3, 0.6]]
        b = [[2.0, 0.5, 0.2, 0.2, 0.2], [4.0, 0.9, 0.9, 0.0, 0.9]]
        parts = [("element" if which in (None, 0) else "holdout"),
                 ("element" if which in (None, 1) else "holdout")]
        case("add_identity_points_" + part_name,
             "cut(1 by 2) + cut(2 by 1) = merge(1, 2): the three cases add up", E, "symmetric",
             [{"part": parts[0], "channels": PT, "samples": a},
              {"part": parts[1], "channels": PT, "samples": b}])
    n = 100000
    zs = [f32((i + 1) * 1e-3) for i in range(n)]
    assert len(set(zs)) == n
    case("hundred_thousand_points", "10^5 points of α = 1e-5 spaced 1e-3: error growth", E,
         "symmetric",
         [el([[z, 1e-5, [1e-5, 2e-5, 5e-6][i % 3]] for i, z in enumerate(zs)], ["Z", "A", "R"])],
         bound=growth(n, "a running product of 10^5 transmittances"))

    # Coloured alpha.
    case("coloured_alpha_one_lane_opaque", "AR = 1, AG = AB = 0: red is hidden, green and blue add",
         E, "symmetric",
         [el([[1.0, 1 / 3, 1.0, 0.0, 0.0, 0.5, 0.1, 0.2]], CPT),
          el([[2.0, 0.5, 0.5, 0.5, 0.5, 0.3, 0.4, 0.5]], CPT)])
    case("coloured_alpha_without_A", "an input with only AR, AG, AB: A is their mean", E,
         "symmetric",
         [el([[1.0, 0.9, 0.3, 0.6, 0.4, 0.2, 0.3]], ["Z", "AR", "AG", "AB", "R", "G", "B"]),
          el([[2.0, 0.5, 0.25, 0.25, 0.25]]),
          ho([[1.5, 0.2, 0.4, 0.8]], ["Z", "AR", "AG", "AB"])])
    case("coloured_alpha_volume_exp", "coloured fog: each colour's shape uses its own lane",
         E, "symmetric",
         [el([[1.0, 3.0, 0.5, 0.9, 0.1, 0.0, 0.6, 0.05, 0.1]], CVOL),
          el([[2.0, 4.0, 0.5, 0.3, 0.3, 0.3]], VOL), el([[2.5, 0.5, 0.5, 0.5, 0.5]])])
    case("coloured_alpha_volume_lin", "coloured linear fog cut by a mono holdout fog",
         L, "symmetric",
         [el([[1.0, 3.0, 0.5, 0.9, 0.1, 0.0, 0.6, 0.05, 0.1]], CVOL),
          ho([[2.0, 4.0, 0.5]], ["Z", "ZBack", "A"])])

    # Coincident points.
    pair = [el([[1.0, 0.5, 0.5, 0.0, 0.0]]), el([[1.0, 0.8, 0.0, 0.4, 0.0]])]
    for pol, m in (("midpoint", L), ("log", E), ("ordered", E), ("symmetric", E),
                   ("symmetric", L)):
        case("coincident_pair_%s_%s" % (pol, m[:3]), "two points at one depth, policy " + pol,
             m, pol, pair)
    triple = [el([[2.0, 0.5, 0.5, 0.0, 0.0]]), el([[2.0, 0.3, 0.0, 0.3, 0.0]]),
              el([[2.0, 0.7, 0.0, 0.0, 0.7]]), el([[1.0, 0.25, 0.1, 0.1, 0.1]])]
    for pol in ("midpoint", "log", "ordered"):
        case("coincident_triple_" + pol, "three points at one depth behind another, policy " + pol,
             L if pol == "midpoint" else E, pol, triple,
             expect=({"R": 0.1 + 0.75 * 0.5 * (1 - (0.3 + 0.7) / 2 + 0.3 * 0.7 / 3)}
                     if pol == "midpoint" else None))
    case("coincident_with_holdout_midpoint", "a holdout point in the group attenuates", L,
         "midpoint", [el([[1.0, 0.6, 0.3, 0.2, 0.1]]), ho([[1.0, 0.5], [1.0, 0.25]], ["Z", "A"])])
    case("coincident_with_holdout_log", "a holdout point in the group attenuates", E, "log",
         [el([[1.0, 0.6, 0.3, 0.2, 0.1]]), ho([[1.0, 0.5], [1.0, 0.25]], ["Z", "A"])])
    case("coincident_with_holdout_ordered", "holdout first in input order hides half", E,
         "ordered", [ho([[1.0, 0.5]], ["Z", "A"]), el([[1.0, 0.6, 0.3, 0.2, 0.1]])])
    opaque2 = [el([[1.0, 1.0, 1.0, 0.0, 0.0]]), el([[1.0, 1.0, 0.0, 1.0, 0.0]]),
               el([[1.0, 0.5, 0.0, 0.0, 0.5]])]
    for pol, m in (("log", E), ("midpoint", L), ("ordered", E)):
        case("coincident_two_opaque_" + pol, "two opaque points and a half one at one depth",
             m, pol, opaque2)
    case("coincident_zero_alpha_log", "all-zero α in a log group: weights 1 (additive)", E, "log",
         [el([[1.0, 0.0, 0.1, 0.0, 0.0]]), el([[1.0, 0.0, 0.0, 0.2, 0.0]])])
    case("coincident_zero_and_half_log", "α = 0 member of a log group: u/α → 1", E, "log",
         [el([[1.0, 0.0, 0.1, 0.0, 0.0]]), el([[1.0, 0.5, 0.0, 0.2, 0.0]])])
    case("coincident_tiny_log", "tiny α in a log group keeps relative accuracy", E, "log",
         [el([[1.0, 1e-30, 1e-30, 0.0, 0.0]]), el([[1.0, 3e-30, 0.0, 3e-30, 0.0]])], bound=TINY)
    case("zero_thickness_volume_midpoint", "Z == ZBack is a point, coincident with another", L,
         "midpoint", [el([[1.0, 1.0, 0.5, 0.5, 0.0, 0.0]], VOL), el([[1.0, 0.5, 0.0, 0.5, 0.0]])])
    case("zero_thickness_volume_log", "Z == ZBack is a point, coincident with another", E,
         "log", [el([[1.0, 1.0, 0.5, 0.5, 0.0, 0.0]], VOL), el([[1.0, 0.5, 0.0, 0.5, 0.0]])])
    n = 1000
    big = [[1.0, f32(0.001 * (1 + i % 7)), f32(0.001 * (1 + i % 5)), f32(0.0005 * (i % 3)), 0.0]
           for i in range(n)]
    front = [[0.5, 0.125, 0.0, 0.0, 0.125]]
    back = [[2.0, 1.0, 0.25, 0.5, 1.0]]
    for pol, m in (("midpoint", L), ("log", E), ("ordered", E)):
        case("coincident_1000_" + pol, "1000 points at one depth (7 distinct α), policy " + pol,
             m, pol, [el(front + big), el(back)],
             bound=growth(n, "a group of 1000: products and sums over its members"))

    # Volumes.
    both("single_volume", "one volume flattens to its own α and colour", "symmetric",
         [el([[1.0, 2.0, 0.5, 0.4, 0.2, 0.1]], VOL)])
    both("volume_point_inside", "a point in the middle of a volume", "symmetric",
         [el([[1.0, 3.0, 0.6, 0.6, 0.0, 0.0]], VOL), el([[2.0, 0.5, 0.0, 0.5, 0.0]])])
    both("volume_points_at_ends", "points at a volume's front and back are unambiguous",
         "symmetric",
         [el([[1.0, 3.0, 0.6, 0.6, 0.0, 0.0]], VOL),
          el([[1.0, 0.5, 0.0, 0.5, 0.0], [3.0, 0.5, 0.0, 0.0, 0.5]])])
    both("overlap_partial_opaque_point", "volumes overlapping partially, opaque point in one",
         "symmetric",
         [el([[1.0, 3.0, 0.6, 0.3, 0.1, 0.0]], VOL), el([[2.0, 4.0, 0.7, 0.0, 0.35, 0.2]], VOL),
          el([[3.5, 1.0, 0.2, 0.2, 0.2]])])
    both("overlap_opaque_point_in_both", "an opaque point inside two overlapping volumes",
         "symmetric",
         [el([[1.0, 3.0, 0.6, 0.3, 0.1, 0.0]], VOL), el([[2.0, 4.0, 0.7, 0.0, 0.35, 0.2]], VOL),
          el([[2.5, 1.0, 0.2, 0.2, 0.2]])])
    both("overlapping_volumes_one_image", "three overlapping volumes stored in one image",
         "symmetric",
         [el([[2.0, 5.0, 0.5, 0.1, 0.2, 0.3], [1.0, 3.0, 0.4, 0.3, 0.0, 0.1],
              [2.5, 2.75, 0.9, 0.0, 0.5, 0.0], [4.0, 4.0, 0.3, 0.1, 0.1, 0.1]], VOL)])
    both("equal_z_different_zback", "samples sharing Z with different ZBack (and a point)",
         "symmetric",
         [el([[1.0, 2.0, 0.5, 0.5, 0.0, 0.0], [1.0, 4.0, 0.5, 0.0, 0.5, 0.0],
              [1.0, 1.0, 0.25, 0.0, 0.0, 0.25]], VOL), el([[1.5, 0.5, 0.1, 0.1, 0.1]])])
    both("volume_alpha_one", "an opaque volume with points in front, inside and behind",
         "symmetric",
         [el([[1.0, 2.0, 1.0, 0.8, 0.4, 0.2]], VOL),
          el([[0.5, 0.25, 0.1, 0.0, 0.0], [1.5, 0.5, 0.0, 0.5, 0.0], [3.0, 0.5, 0.0, 0.0, 0.5]])])
    fog = f32(1 - 1e-9)
    assert fog == 1.0
    both("thick_fog_rounds_to_one", "α = 1 - 1e-9 is 1.0 in f32, cut by a thin holdout fog",
         "symmetric",
         [el([[1.0, 2.0, 1 - 1e-9, 0.9, 0.5, 0.1]], VOL), el([[1.5, 0.5, 0.5, 0.5, 0.5]]),
          ho([[0.5, 1.5, 0.3]], ["Z", "ZBack", "A"])])
    both("volume_alpha_one_minus_ulp", "fog of α = 1 - 2^-24 in front of a bright point",
         "symmetric",
         [el([[1.0, 2.0, 1 - 2.0**-24, 0.5, 0.25, 0.125]], VOL), el([[1.75, 1.0, 1.0, 1.0, 1.0]]),
          el([[3.0, 1.0, 1.0, 1.0, 1.0]])])
    sat = [[1.0 + i, 2.0 + i, 0.999, 0.5, 0.25 * (i % 2), 0.1] for i in range(20)]
    both("saturating_fog_sequence", "20 abutting fogs of α = .999 then a bright point",
         "symmetric", [el(sat, VOL), el([[30.0, 1.0, 1.0, 1.0, 1.0]])])
    both("saturating_overlapping_fogs", "thick fogs overlapping by half, with a holdout fog",
         "symmetric",
         [el([[1.0 + i, 3.0 + i, 0.99, 0.3, 0.2, 0.1] for i in range(8)], VOL),
          ho([[0.0, 12.0, 0.5]], ["Z", "ZBack", "A"])])
    both("opaque_volume_shares_front_with_fog", "an opaque volume starting where a fog does",
         "symmetric",
         [el([[1.0, 3.0, 1.0, 0.5, 0.5, 0.5]], VOL), ho([[1.0, 2.0, 0.5]], ["Z", "ZBack", "A"]),
          el([[1.0, 4.0, 0.5, 0.2, 0.0, 0.0]], VOL)])
    both("volume_tiny_alpha", "α = 1e-30 fog overlapping a normal one", "symmetric",
         [el([[1.0, 3.0, 1e-30, 1e-30, 0.0, 0.0]], VOL), el([[2.0, 4.0, 0.5, 0.0, 0.5, 0.0]], VOL)],
         bound=TINY)
    both("volume_denormal_alpha", "a denormal-α fog over a point", "symmetric",
         [el([[1.0, 3.0, 1e-40, 1e-40, 0.0, 0.0]], VOL), el([[2.0, 0.5, 0.0, 0.5, 0.0]])],
         bound=TINY)
    both("volume_zero_alpha_colour", "α = 0 volume: colour rises linearly, cut by a fog",
         "symmetric",
         [el([[1.0, 3.0, 0.0, 0.4, 0.2, 0.0]], VOL), ho([[2.0, 4.0, 0.75]], ["Z", "ZBack", "A"])])
    both("cutout_volumes", "a fog cut out by a partially overlapping holdout fog and point",
         "symmetric",
         [el([[1.0, 3.0, 0.8, 0.4, 0.3, 0.2]], VOL),
          ho([[2.0, 5.0, 0.6], [2.5, 2.5, 0.5]], ["Z", "ZBack", "A"])])
    for cut, parts in (("cut_1_by_2", ("element", "holdout")), ("cut_2_by_1", ("holdout", "element")),
                       ("merge", ("element", "element"))):
        both("add_identity_volumes_" + cut, "cut(1 by 2) + cut(2 by 1) = merge(1, 2) on volumes",
             "symmetric",
             [{"part": parts[0], "channels": VOL,
               "samples": [[1.0, 3.0, 0.5, 0.5, 0.0, 0.0], [3.5, 3.5, 0.5, 0.2, 0.2, 0.0]]},
              {"part": parts[1], "channels": VOL,
               "samples": [[2.0, 4.0, 0.5, 0.0, 0.5, 0.0], [3.5, 3.5, 0.5, 0.0, 0.2, 0.2]]}])
    both("coincident_points_inside_volume", "a coincident pair inside a fog", "symmetric",
         [el([[1.0, 3.0, 0.5, 0.2, 0.2, 0.2]], VOL),
          el([[2.0, 0.5, 0.5, 0.0, 0.0], [2.0, 0.3, 0.0, 0.3, 0.0]])])

    # More coincidence and overlap.
    case("coincident_coloured_log", "a log group per lane: opaque in red only", E, "log",
         [el([[1.0, 0.6, 1.0, 0.4, 0.4, 0.5, 0.1, 0.1]], CPT),
          el([[1.0, 0.5, 0.5, 0.5, 0.5, 0.25, 0.25, 0.25]], CPT), el([[0.5, 0.2, 0.1, 0.1, 0.1]])])
    case("coincident_coloured_midpoint", "a midpoint group per lane, A the mean of AR, AG, AB",
         L, "midpoint",
         [el([[1.0, 1.0, 0.2, 0.0, 0.5, 0.1, 0.0]], ["Z", "AR", "AG", "AB", "R", "G", "B"]),
          el([[1.0, 0.5, 0.25, 0.25, 0.25]]), ho([[1.0, 0.3]], ["Z", "A"])])
    case("coincident_ordered_stored_order", "ordered follows stored index, not depth order", E,
         "ordered",
         [el([[2.0, 0.5, 0.0, 0.5, 0.0], [1.0, 0.25, 0.25, 0.0, 0.0], [2.0, 0.8, 0.8, 0.0, 0.0]]),
          ho([[2.0, 0.5]], ["Z", "A"]), el([[2.0, 0.4, 0.0, 0.0, 0.4]])])
    both("points_at_abutting_volume_boundary", "coincident points where one fog ends, the next begins",
         "symmetric",
         [el([[1.0, 2.0, 0.5, 0.2, 0.1, 0.0], [2.0, 3.0, 0.5, 0.0, 0.1, 0.2]], VOL),
          el([[2.0, 0.3, 0.3, 0.0, 0.0], [2.0, 0.6, 0.0, 0.6, 0.0]])])
    both("point_at_front_of_opaque_volume", "a point exactly at an opaque fog's front is in front",
         "symmetric",
         [el([[1.0, 2.0, 1.0, 0.5, 0.5, 0.5]], VOL), el([[1.0, 0.5, 0.0, 0.5, 0.0]])])
    both("many_overlapping_volumes_12", "12 volumes over one span: a degree-11 integrand",
         "symmetric",
         [el([[1.0, 2.0, f32(0.05 + 0.07 * i), 0.03 * i, 0.02, 0.01 * (i % 3)] for i in range(12)],
             VOL)])
    both("many_overlapping_volumes_24", "24 staggered overlapping volumes and two holdout fogs",
         "symmetric",
         [el([[1.0 + 0.125 * i, 3.0 + 0.25 * i, f32(0.02 + 0.023 * i), 0.01 * (i % 4),
               0.005 * i, 0.02] for i in range(24)], VOL),
          ho([[0.0, 6.0, 0.3], [4.0, 14.0, 0.9]], ["Z", "ZBack", "A"])],
         bound=growth(26, "26 overlapping layers: products of 26 transmittances"))
    both("extreme_alpha_overlap", "fogs of α = 1 - 2^-24 and 1e-30 overlapping, with a point",
         "symmetric",
         [el([[1.0, 3.0, 1 - 2.0**-24, 0.5, 0.0, 0.0]], VOL), el([[2.0, 4.0, 1e-30, 0.0, 1e-30, 0.0]],
                                                             VOL),
          el([[0.5, 1.5, 1e-30, 0.0, 0.0, 1e-30]], VOL)], bound=TINY)
    both("linear_opaque_volume_overlaps", "an opaque linear volume overlapped by a fog",
         "symmetric",
         [el([[1.0, 3.0, 1.0, 0.6, 0.3, 0.0]], VOL), el([[2.0, 4.0, 0.5, 0.0, 0.3, 0.6]], VOL)])
    both("thin_volume_at_1e7_nearly_opaque", "one-ulp span at 1e7 of α = 1 - 2^-24 over a point",
         "symmetric",
         [el([[1e7, 1e7 + 1, 1 - 2.0**-24, 0.25, 0.5, 0.0]], VOL),
          el([[1e7 + 1, 1.0, 1.0, 1.0, 1.0]]), ho([[1e7 - 1, 1e7 + 2, 0.25]], ["Z", "ZBack", "A"])])

    # Depth scale.
    z6, q6 = 1e6, 0.0625
    assert f32(z6 + q6) == z6 + q6 and f32(z6 + q6 / 2) != z6 + q6 / 2
    both("depth_1e6_ulp_spans", "at Z = 1e6 (f32 spacing .0625) overlapping one-ulp volumes",
         "symmetric",
         [el([[z6, z6 + 2 * q6, 0.5, 0.5, 0.0, 0.0], [z6 + q6, z6 + 3 * q6, 0.5, 0.0, 0.5, 0.0]],
             VOL), el([[z6 + 2 * q6, 0.5, 0.0, 0.0, 0.5]])])
    z7 = 1e7
    assert f32(z7 + 1) == z7 + 1 and f32(z7 + 0.5) != z7 + 0.5
    both("depth_1e7_ulp_spans", "at Z = 1e7 (f32 spacing 1) overlapping one-ulp volumes",
         "symmetric",
         [el([[z7, z7 + 2, 0.7, 0.7, 0.0, 0.0]], VOL),
          ho([[z7 + 1, z7 + 3, 0.5]], ["Z", "ZBack", "A"]), el([[z7 + 1, 0.5, 0.0, 0.5, 0.0]])])
    z4, q4 = 1e4, 2.0**-10
    assert f32(z4 + q4) == z4 + q4
    both("depth_1e4_spans_1e-3", "spans of 2^-10 ≈ 1e-3 at Z = 1e4", "symmetric",
         [el([[z4 + k * q4, z4 + (k + 2) * q4, 0.3, 0.1 * (k + 1), 0.05, 0.0] for k in range(5)],
             VOL)])

    # Many inputs, mixed.
    mixed = [el([[1.0, 4.0, 0.6, 0.3, 0.2, 0.1], [5.0, 5.0, 0.5, 0.1, 0.1, 0.4]], VOL),
             el([[2.0, 0.5, 0.5, 0.0, 0.0], [6.0, 1.0, 0.2, 0.2, 0.2]]),
             el([[3.0, 7.0, 0.8, 0.0, 0.6, 0.2], [5.0, 5.0, 0.25, 0.0, 0.0, 0.25]], VOL),
             ho([[2.5, 5.5, 0.4], [6.0, 6.0, 0.5]], ["Z", "ZBack", "A"])]
    for pol in ("symmetric", "ordered"):
        both("mixed_four_inputs_" + pol,
             "three elements and a holdout: points, fogs, coincidences (%s)" % pol, pol, mixed)

    # Depth slices: what lies in [near, far), then flattened (the slice's pieces are stored in
    # f32, so these bounds are f32's).
    case("slice_points_half_open", "points at near, inside and at far: [near, far) keeps two",
         E, "symmetric",
         [el([[1.0, 0.5, 0.5, 0.0, 0.0], [1.5, 0.25, 0.0, 0.25, 0.0], [2.0, 0.5, 0.0, 0.0, 0.5],
              [0.5, 0.9, 0.9, 0.9, 0.9]])], bound=sliced(2), depth_slice=(1.0, 2.0))
    both("slice_volume_middle", "a fog cut at both ends", "symmetric",
         [el([[1.0, 5.0, 0.8, 0.4, 0.3, 0.2]], VOL)], bound=sliced(1), depth_slice=(2.0, 3.5))
    both("slice_overlap_holdout", "overlapping fogs, a point and a holdout fog, sliced",
         "symmetric",
         [el([[1.0, 3.0, 0.6, 0.3, 0.1, 0.0]], VOL), el([[2.0, 4.0, 0.7, 0.0, 0.35, 0.2]], VOL),
          el([[2.5, 0.5, 0.2, 0.2, 0.2]]), ho([[0.5, 6.0, 0.5]], ["Z", "ZBack", "A"])],
         bound=sliced(4), depth_slice=(1.5, 3.25))
    case("slice_coloured_alpha", "a coloured fog sliced: each colour follows its own lane", E,
         "symmetric",
         [el([[1.0, 3.0, 0.5, 0.9, 0.1, 0.0, 0.6, 0.05, 0.1]], CVOL),
          el([[2.0, 4.0, 0.5, 0.3, 0.3, 0.3]], VOL)], bound=sliced(2), depth_slice=(1.5, 2.5))
    case("slice_alpha_zero_colour", "an α = 0 linear fog sliced: colour by width", L,
         "symmetric", [el([[1.0, 3.0, 0.0, 0.4, 0.2, 0.0]], VOL), el([[2.0, 0.5, 0.0, 0.5, 0.0]])],
         bound=sliced(2), depth_slice=(1.5, 2.75))
    case("slice_opaque_linear_back", "the back of an opaque linear volume: the rest is opaque",
         L, "symmetric", [el([[1.0, 3.0, 1.0, 0.6, 0.3, 0.0]], VOL), el([[2.0, 4.0, 0.5, 0.0, 0.3, 0.6]], VOL)],
         bound=sliced(2), depth_slice=(2.5, 5.0))
    case("slice_models", "a linear and an exponential fog, overlapping, sliced", E, "symmetric",
         [dict(el([[1.0, 3.0, 0.6, 0.3, 0.1, 0.0]], VOL), model=L),
          el([[2.0, 4.0, 0.7, 0.0, 0.35, 0.2]], VOL)], bound=sliced(2), depth_slice=(1.5, 3.5))

    # Inputs recording different volume models: each sample under its own input's model.
    def lin(inp):
        return dict(inp, model=L)

    def exp(inp):
        return dict(inp, model=E)

    case("models_overlap_linear_exponential", "a linear fog overlapping an exponential one",
         E, "symmetric",
         [lin(el([[1.0, 3.0, 0.6, 0.3, 0.1, 0.0]], VOL)), el([[2.0, 4.0, 0.7, 0.0, 0.35, 0.2]], VOL)])
    case("models_overlap_exponential_linear", "the same scene with the models swapped",
         L, "symmetric",
         [el([[1.0, 3.0, 0.6, 0.3, 0.1, 0.0]], VOL), exp(el([[2.0, 4.0, 0.7, 0.0, 0.35, 0.2]], VOL))])
    for cut, parts in (("cut_1_by_2", ("element", "holdout")), ("cut_2_by_1", ("holdout", "element")),
                       ("merge", ("element", "element"))):
        case("models_add_identity_" + cut,
             "linear and exponential inputs: cut(1 by 2) + cut(2 by 1) = merge(1, 2)", E,
             "symmetric",
             [{"part": parts[0], "channels": VOL, "model": L,
               "samples": [[1.0, 3.0, 0.5, 0.5, 0.0, 0.0], [3.5, 3.5, 0.5, 0.2, 0.2, 0.0]]},
              {"part": parts[1], "channels": VOL,
               "samples": [[2.0, 4.0, 0.5, 0.0, 0.5, 0.0], [3.5, 3.5, 0.5, 0.0, 0.2, 0.2]]}])
    for pol in ("symmetric", "ordered"):
        case("models_coincident_points_" + pol,
             "coincident points of a linear and an exponential input, policy " + pol, E, pol,
             [lin(el([[1.0, 0.5, 0.5, 0.0, 0.0], [2.0, 0.9, 0.0, 0.9, 0.0]])),
              el([[1.0, 0.8, 0.0, 0.4, 0.0], [2.0, 0.3, 0.1, 0.1, 0.1]]),
              lin(el([[2.0, 0.6, 0.0, 0.0, 0.6]]))])
    case("models_opaque_fog_over_linear", "an opaque exponential fog starting inside a linear one",
         L, "symmetric",
         [el([[1.0, 3.0, 0.5, 0.2, 0.4, 0.6]], VOL), exp(el([[2.0, 4.0, 1.0, 0.9, 0.1, 0.0]], VOL)),
          el([[1.5, 0.25, 0.1, 0.1, 0.1]])])
    case("models_opaque_linear_in_fog", "an opaque linear volume inside an exponential fog",
         E, "symmetric",
         [el([[1.0, 5.0, 0.8, 0.4, 0.3, 0.2]], VOL), lin(el([[2.0, 3.0, 1.0, 0.0, 0.5, 0.5]], VOL))])
    case("models_holdout_linear_fog", "an exponential fog cut out by a linear holdout fog",
         E, "symmetric",
         [el([[1.0, 3.0, 0.8, 0.4, 0.3, 0.2]], VOL),
          lin(ho([[2.0, 5.0, 0.6], [2.5, 2.5, 0.5]], ["Z", "ZBack", "A"]))])
    case("models_coloured_alpha", "coloured linear fog over a coloured exponential one",
         E, "symmetric",
         [lin(el([[1.0, 3.0, 0.5, 0.9, 0.1, 0.0, 0.6, 0.05, 0.1]], CVOL)),
          el([[2.0, 4.0, 0.5, 0.2, 0.6, 0.7, 0.1, 0.3, 0.5]], CVOL)])
    case("models_tiny_and_thick", "α = 1e-30 linear fog through an α = 1 - 2^-24 exponential one",
         E, "symmetric",
         [lin(el([[1.0, 3.0, 1e-30, 1e-30, 0.0, 0.0]], VOL)),
          el([[2.0, 4.0, 1 - 2.0**-24, 0.0, 0.5, 0.0]], VOL), el([[5.0, 1.0, 1.0, 1.0, 1.0]])],
         bound=TINY)
    case("models_depth_1e6_ulp_spans", "mixed one-ulp spans at Z = 1e6 (f32 spacing .0625)",
         E, "symmetric",
         [lin(el([[z6, z6 + 2 * q6, 0.5, 0.5, 0.0, 0.0]], VOL)),
          el([[z6 + q6, z6 + 3 * q6, 0.5, 0.0, 0.5, 0.0]], VOL), el([[z6 + 2 * q6, 0.5, 0.0, 0.0, 0.5]])])
    case("models_many_staggered", "12 staggered fogs, linear and exponential inputs alternating",
         E, "symmetric",
         [(lin if i % 2 else exp)(el([[1.0 + 0.25 * i, 3.0 + 0.5 * i, f32(0.05 + 0.07 * i),
                                       0.03 * i, 0.02, 0.01 * (i % 3)]], VOL)) for i in range(12)],
         bound=growth(12, "12 overlapping layers: products of 12 transmittances"))


def round_inputs(inputs):
    """Inputs with every number rounded to f32 (a Python float holding the f32 value)."""
    out = []
    for inp in inputs:
        rows = [[f32(INF if v == "inf" else v) for v in row] for row in inp["samples"]]
        r = {"part": inp["part"], "channels": inp["channels"], "samples": rows}
        if "model" in inp:
            r["model"] = inp["model"]
        out.append(r)
    return out


def self_check():
    """The two midpoint methods agree on a group both can do (one opaque member included)."""
    group = [Fraction(f32(0.01 * (1 + i % 7))) for i in range(40)] + [Fraction(1)]
    for x, y in zip(midpoint_weights_exact(group), midpoint_weights_quad(group)):
        assert abs(x - y) <= mpf(10) ** -45 * abs(x), (x, y)


def generate():
    self_check()
    CASES.clear()
    build()
    names = [c["name"] for c in CASES]
    assert len(names) == len(set(names)), "case names must be unique"
    result = []
    for c in CASES:
        inputs = round_inputs(c["inputs"])
        got = composite(c["model"], c["coincidence"], inputs, c["depth_slice"])
        for k, v in (c["expect"] or {}).items():
            # Hand values use unrounded inputs: a sanity check of the formulas, to f32 accuracy.
            assert abs(got[k] - mpf(v)) <= 1e-6 * max(1, abs(v)), (c["name"], k, got[k], v)
        for lane in ("A", "AR", "AG", "AB"):
            if lane in got:
                assert -mpf(10) ** -45 <= got[lane] <= 1 + mpf(10) ** -45, (c["name"], lane)
        entry = {
            "name": c["name"],
            "why": c["why"],
            "model": c["model"],
            "coincidence": c["coincidence"],
            **({"slice": [f32_text(v) for v in c["depth_slice"]]} if c["depth_slice"] else {}),
            "inputs": [dict({"part": i["part"], "channels": i["channels"],
                             "samples": [[f32_text(v) for v in row] for row in i["samples"]]},
                            **({"model": i["model"]} if "model" in i else {}))
                       for i in inputs],
            "expected": {k: dec(v) for k, v in got.items()},
            "bound": c["bound"],
        }
        if c["name"] in KNOWN_FAILURES:
            entry["known_failure"] = KNOWN_FAILURES[c["name"]]
        result.append((entry, got))
    check_add_identity(result)
    return [e for e, _ in result]


def check_add_identity(result):
    """Self-check: the two cutouts of each add_identity triple sum to the merge."""
    by = {e["name"]: g for e, g in result}
    for name in by:
        if "_cut_1_by_2" in name:
            other, merged = name.replace("cut_1_by_2", "cut_2_by_1"), name.replace("cut_1_by_2", "merge")
            for k in by[merged]:
                s = by[name][k] + by[other][k]
                assert abs(s - by[merged][k]) <= mpf(10) ** -40, (name, k)


def render(cases):
    """Deterministic JSON text: one sample row per line."""
    lines = ["{", ' "format": "deepcut conformance vectors 1",',
             ' "note": ' + json.dumps(
                 "Generated by scripts/oracle.py (mpmath, 50 digits); do not edit. Inputs are f32 "
                 "values; expected values have 25 significant digits. Pass if |got - want| <= "
                 "max(relative*|want|, absolute).") + ",",
             ' "cases": [']
    for ci, c in enumerate(cases):
        lines.append("  {")
        for key in ("name", "why", "model", "coincidence", "slice"):
            if key in c:
                lines.append("   %s: %s," % (json.dumps(key), json.dumps(c[key], ensure_ascii=False)))
        lines.append('   "inputs": [')
        for ii, inp in enumerate(c["inputs"]):
            model = ', "model": %s' % json.dumps(inp["model"]) if "model" in inp else ""
            head = '    {"part": %s%s, "channels": %s, "samples": [' % (
                json.dumps(inp["part"]), model,
                json.dumps(inp["channels"], separators=(", ", ": ")))
            tail = "]}" + ("," if ii + 1 < len(c["inputs"]) else "")
            rows = inp["samples"]
            if not rows:
                lines.append(head + tail)
                continue
            lines.append(head)
            for ri, row in enumerate(rows):
                lines.append("     " + json.dumps(row, separators=(",", ":"))
                             + ("," if ri + 1 < len(rows) else ""))
            lines.append("    " + tail)
        lines.append("   ],")
        lines.append('   "expected": ' + json.dumps(c["expected"], separators=(", ", ": ")) + ",")
        lines.append('   "bound": ' + json.dumps(c["bound"], separators=(", ", ": "),
                                                  ensure_ascii=False)
                     + ("," if "known_failure" in c else ""))
        if "known_failure" in c:
            lines.append('   "known_failure": ' + json.dumps(c["known_failure"],
                                                            ensure_ascii=False))
        lines.append("  }" + ("," if ci + 1 < len(cases) else ""))
    lines.append(" ]")
    lines.append("}")
    return "\n".join(lines) + "\n"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true",
                    help="exit 1 if the checked-in vectors differ from a fresh generation")
    ap.add_argument("--out", type=Path, default=OUT)
    args = ap.parse_args()
    text = render(generate())
    if args.check:
        try:
            old = args.out.read_text(encoding="utf-8")
        except FileNotFoundError:
            old = None
        if old != text:
            print("oracle: %s is out of date; run python3 scripts/oracle.py" % args.out,
                  file=sys.stderr)
            return 1
        print("oracle: %s is up to date (mpmath %s)" % (args.out, mpmath.__version__))
        return 0
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text, encoding="utf-8")
    print("oracle: wrote %d cases to %s" % (len(CASES), args.out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
