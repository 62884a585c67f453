"""Property-based tests over the whole public API of ``course_lib`` (issue 19).

The public API is enumerated programmatically: every module under ``course_lib`` (private
modules ``_x`` and ``__main__`` skipped), every name in its ``__all__`` that is a function or
class *defined there* (re-exports are counted once, where they live), and each class's
constructor and public methods (properties are not enumerated: they take no argument).
Every enumerated callable needs a case in :mod:`api_cases` (a factory of valid arguments
and, per argument, the kind of bad value that applies) or an entry, with its reason, on
:data:`api_cases.ALLOW`; a new function without either fails :func:`test_every_callable_has_a_case`.

For each case the valid call must succeed, ``rng`` must accept ``None``, ``0`` and a
``Generator``, and every call with ONE argument corrupted must either

* raise ``ValueError`` / ``TypeError`` (``RuntimeError`` for environment state) whose message
  names the argument, or
* (only for values that are merely extreme, such as ``1e300`` where no range is documented)
  return a finite result of the valid call's shape.

Anything else is reported: ``silent`` (a clearly invalid value accepted, or a non-finite /
wrongly shaped result), ``internal`` (IndexError, AttributeError, KeyError, numpy's
broadcasting or conversion errors, ...), ``unnamed`` (a ValueError/TypeError whose message
does not name the argument), ``hang`` (no answer within the time limit).

The fixed bad values of each kind run for every argument; hypothesis then draws further
values from the same families (``derandomize=True``, no database, so runs are reproducible).

Audit mode: ``python tests/test_api.py --audit`` prints counts per outcome and every failure.
"""
from __future__ import annotations

import dataclasses
import importlib
import inspect
import math
import numbers
import pkgutil
import re
import signal
import sys
import time
import warnings
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, strategies as st

sys.path.insert(0, str(Path(__file__).resolve().parent))
import api_cases  # noqa: E402
from api_cases import ALLOW, CASES, Case  # noqa: E402

import course_lib  # noqa: E402

TIME_LIMIT = 30         # seconds per corrupted call before it counts as a hang (generous: CI shares 2 cores)
VALID_TIME_LIMIT = 120  # the valid call may compile a numba kernel
HYPOTHESIS_EXAMPLES = 6

# ---------------------------------------------------------------------------------------------
# Enumeration
# ---------------------------------------------------------------------------------------------


BROKEN: dict[str, str] = {}


def public_modules():
    """Names of the public modules under course_lib (no ``_x`` part, no ``__main__``)."""
    names = ["course_lib"]
    for info in pkgutil.walk_packages(course_lib.__path__, "course_lib.", onerror=lambda n: None):
        parts = info.name.split(".")[1:]
        if any(p.startswith("_") for p in parts):
            continue
        names.append(info.name)
    return sorted(names)


def _public_methods(cls):
    out = []
    for k, v in vars(cls).items():
        if k.startswith("_"):
            continue
        if inspect.isfunction(v) or isinstance(v, (staticmethod, classmethod)):
            out.append(k)
    return out


def enumerate_api():
    """``(full_name, obj, owner)`` for every public callable; ``owner`` is the class of a method.

    Also returns the modules that lack ``__all__``.
    """
    items, seen, no_all = [], set(), []
    for name in public_modules():
        try:
            mod = importlib.import_module(name)
        except Exception as e:  # noqa: BLE001 -- reported by test_every_public_module_imports
            BROKEN[name] = f"{type(e).__name__}: {e}"
            continue
        names = getattr(mod, "__all__", None)
        if names is None:
            no_all.append(name)
            continue
        for a in names:
            obj = getattr(mod, a, None)
            if not (inspect.isfunction(obj) or inspect.isclass(obj)):
                continue
            if getattr(obj, "__module__", None) != name or id(obj) in seen:
                continue
            seen.add(id(obj))
            full = f"{name}.{obj.__qualname__}"
            items.append((full, obj, None))
            if inspect.isclass(obj):
                for m in _public_methods(obj):
                    items.append((f"{full}.{m}", getattr(obj, m), obj))
    return items, no_all


def matches(key, full):
    """A registry key names ``full`` if its last part is ``full``'s and its parts appear in order.

    So ``"ppo.GaussianPolicy.mean"`` still names ``course_lib.ppo.policy.GaussianPolicy.mean``
    after ``ppo.py`` became a package; a key should be the shortest unambiguous one.
    """
    k, f = key.split("."), full.split(".")
    if k[-1] != f[-1]:
        return False
    if len(f) > 1 and f[-2][:1].isupper() and (len(k) < 2 or k[-2] != f[-2]):
        return False       # a method is named with its class
    it = iter(f[:-1])
    return all(part in it for part in k[:-1])


def find_case(full):
    """The most specific registry key naming ``full``, or None."""
    hits = [k for k in CASES if matches(k, full)]
    if not hits:
        return None
    return max(hits, key=lambda k: len(k.split(".")))


def allowed(full):
    return any(matches(k, full) for k in ALLOW)


API, NO_ALL = enumerate_api()

# ---------------------------------------------------------------------------------------------
# Bad values: one family per kind of argument
# ---------------------------------------------------------------------------------------------

RNG_NAMES = {"rng"}
INDEX_NAMES = {"s", "a", "state", "action", "reset_state", "recurrent_state", "s_next", "g", "goal",
               "k"}
#: default ranges by argument name: (low, high, low_open, high_open)
RANGES = {
    "gamma": (0, 1, False, False), "epsilon": (0, 1, False, False), "eps": (0, None, True, False),
    "alpha": (0, None, True, False), "alpha_p": (0, None, True, False), "alpha_v": (0, None, True, False),
    "lr": (0, None, True, False), "beta": (0, 1, False, True), "tau": (0, None, True, False),
    "sigma": (0, None, True, False), "std": (0, None, True, False), "dt": (0, None, True, False),
    "tol": (0, None, False, False), "q_rate": (0, None, True, False), "critic_rate": (0, None, True, False),
    "actor_rate": (0, None, True, False), "baseline_rate": (0, 1, False, False),
    "lambda_rate": (0, None, True, False), "lam": (0, 1, False, False), "h": (0, None, True, False),
    "slip": (0, 1, False, False), "max_speed": (0, None, True, False), "radius": (0, None, True, False),
    "p": (0, 1, False, False), "beta1": (0, 1, False, True), "beta2": (0, 1, False, True),
    "clip": (0, None, True, False), "metric_std": (0, None, True, False), "z": (0, None, True, False),
    "width": (0, None, True, False), "decay": (0, 1, True, False), "l2": (0, None, False, False),
}


@dataclasses.dataclass
class Bad:
    label: str
    value: object
    strict: bool = True      # True: any return is silent garbage; False: finite, right shape is fine


class _Str:
    """An object that is not a number, an array, or anything the library knows."""

    def __repr__(self):
        return "<object>"


def _nan_like(v, fill):
    a = np.array(v, dtype=float, copy=True)
    if a.ndim == 0:
        return float(fill)
    a.flat[0] = fill
    return a


def kind_of(name, value, case: Case):
    """The kind of argument ``name`` with valid value ``value``."""
    if name in case.kinds:
        return case.kinds[name]
    if name in RNG_NAMES or isinstance(value, np.random.Generator):
        return "rng"
    if name in case.dist:
        return "dist"
    if name in case.index:
        return "index"
    if value is None:
        return "skip"
    if isinstance(value, (bool, np.bool_)):
        return "bool"
    if isinstance(value, numbers.Integral):
        return "index" if name in INDEX_NAMES else "count"
    if isinstance(value, numbers.Real):
        return "real"
    if isinstance(value, str):
        return "choice"
    if isinstance(value, np.ndarray) and value.dtype.kind in "iu":
        return "index_array" if name in case.index else "int_array"
    if isinstance(value, np.ndarray) and value.dtype.kind in "fc":
        return "array"
    if isinstance(value, (list, tuple)) and value and all(isinstance(x, numbers.Real) for x in value):
        return "array"
    if callable(value) and not hasattr(value, "__dict__") or inspect.isfunction(value):
        return "callable"
    if isinstance(value, (dict, list, tuple)):
        return "skip"
    return "object"


def bad_values(name, value, case: Case):
    """The fixed bad values for argument ``name`` (valid value ``value``)."""
    kind = kind_of(name, value, case)
    out = []
    if kind == "skip":
        return out
    if kind == "seed":
        return [Bad("seed=1.5", 1.5), Bad("seed='a'", "a"), Bad("seed=-1", -1)]
    if kind == "rng":
        return [Bad("rng=1.5", 1.5), Bad("rng='a'", "a"), Bad("rng=RandomState(0)", np.random.RandomState(0)),
                Bad("rng=-1", -1)]
    if kind == "bool":
        return [Bad("'yes'", "yes"), Bad("2", 2)]
    if kind == "choice":
        return [Bad("'no-such-choice'", "no-such-choice"), Bad("3", 3)]
    if kind in ("callable", "object"):
        return [Bad("a plain object", _Str())]
    if kind == "count":
        low = case.low.get(name, 1)
        out = [Bad("2.5", 2.5), Bad("'3'", "3"), Bad("True", True), Bad(f"{low - 1}", low - 1)]
        if -1 < low - 1:        # -1 is bad only below the lowest valid count (an axis may go negative)
            out.append(Bad("-1", -1))
        if name in case.high:
            out.append(Bad(f"{case.high[name] + 1}", case.high[name] + 1))
        return out
    if kind == "index":
        n = case.index.get(name)
        out = [Bad("-1", -1), Bad("2.5", 2.5), Bad("'0'", "0"), Bad("True", True)]
        if n is not None:
            out.append(Bad(f"{n} (= n)", n))
        return out
    if kind == "real":
        lo, hi, lo_open, hi_open = case.ranges.get(name, RANGES.get(name, (None, None, False, False)))
        out = [Bad("nan", math.nan), Bad("inf", math.inf), Bad("-inf", -math.inf), Bad("'0.5'", "0.5"),
               Bad("True", True), Bad("an array", np.ones(3))]
        out.append(Bad("1e300", 1e300, strict=hi is not None))
        out.append(Bad("-1e300", -1e300, strict=lo is not None))
        if lo is not None:
            out.append(Bad(f"{lo - 0.5}", lo - 0.5))
            if lo_open:
                out.append(Bad(f"{lo} (open end)", float(lo)))
        if hi is not None:
            out.append(Bad(f"{hi + 0.5}", hi + 0.5))
            if hi_open:
                out.append(Bad(f"{hi} (open end)", float(hi)))
        return out
    a = np.asarray(value)
    if kind in ("array", "dist", "int_array", "index_array"):
        if a.dtype.kind in "fc" or kind in ("array", "dist"):
            out += [Bad("nan entry", _nan_like(a, math.nan)), Bad("inf entry", _nan_like(a, math.inf))]
        out += [Bad("string array", np.full(a.shape, "a") if a.ndim else "a"),
                Bad("object array", np.full(a.shape, None, dtype=object) if a.ndim else _Str())]
        if name not in case.free and a.ndim >= 1:
            out.append(Bad("extra axis", np.stack([a, a])))
            out.append(Bad("missing axis", a[0]))
            if a.shape[-1] > 1:
                out.append(Bad("wrong length (last axis)", a[..., :-1]))
        if kind == "dist":
            neg = np.array(a, dtype=float)
            neg[..., 0] -= 1.0     # strictly negative for any valid entry < 1 (0.5 - 0.5 would be 0)
            neg[..., -1] += 1.0
            out += [Bad("negative entry", neg), Bad("sums to 2", 2 * np.asarray(a, dtype=float))]
            if a.shape[-1] > 2:
                short = np.asarray(a, dtype=float)[..., :-1]
                out.append(Bad("wrong length, renormalised", short / short.sum(-1, keepdims=True)))
        if kind == "index_array":
            n = case.index.get(name)
            m = np.array(a, copy=True)
            m.flat[0] = -1
            out.append(Bad("-1 entry", m))
            if n is not None:
                m = np.array(a, copy=True)
                m.flat[0] = n
                out.append(Bad(f"entry {n} (= n)", m))
            out.append(Bad("float entries 0.5", np.full(a.shape, 0.5)))
        if kind == "array" and name in case.nonneg:
            m = np.array(a, dtype=float, copy=True)
            m.flat[0] = -1.0
            out.append(Bad("negative entry", m))
    return out


def strategy_for(name, value, case: Case):
    """A hypothesis strategy of further bad values of the argument's kind (or None)."""
    kind = kind_of(name, value, case)
    if kind == "count":
        low = case.low.get(name, 1)
        return st.one_of(st.integers(max_value=low - 1, min_value=-10 ** 6).map(lambda n: Bad(f"{n}", n)),
                         st.floats(0.1, 1e6).filter(lambda x: x != int(x)).map(lambda x: Bad(f"{x!r}", x)))
    if kind == "index":
        n = case.index.get(name)
        s = st.integers(max_value=-1, min_value=-10 ** 6)
        if n is not None:
            s = st.one_of(s, st.integers(min_value=n, max_value=n + 10 ** 6))
        return s.map(lambda i: Bad(f"{i}", i))
    if kind == "real":
        lo, hi, lo_open, hi_open = case.ranges.get(name, RANGES.get(name, (None, None, False, False)))
        parts = [st.sampled_from([math.nan, math.inf, -math.inf]).map(lambda x: Bad(f"{x!r}", x))]
        if lo is not None:
            parts.append(st.floats(max_value=lo, exclude_max=not lo_open, min_value=-1e300)
                         .map(lambda x: Bad(f"{x!r}", x)))
        if hi is not None:
            parts.append(st.floats(min_value=hi, exclude_min=not hi_open, max_value=1e300)
                         .map(lambda x: Bad(f"{x!r}", x)))
        return st.one_of(*parts)
    if kind == "rng":
        return st.one_of(st.floats(allow_nan=False).map(lambda x: Bad(f"rng={x!r}", x)),
                         st.integers(max_value=-1).map(lambda n: Bad(f"rng={n}", n)),
                         st.text(max_size=3).map(lambda t: Bad(f"rng={t!r}", t)))
    if kind in ("array", "dist"):
        a = np.asarray(value, dtype=float)
        if a.size == 0:
            return None
        bad = st.sampled_from([math.nan, math.inf, -math.inf])

        def put(args):
            i, x = args
            m = np.array(a, copy=True)
            m.flat[i] = x
            return Bad(f"entry {i} = {x!r}", m)
        return st.tuples(st.integers(0, a.size - 1), bad).map(put)
    return None


# ---------------------------------------------------------------------------------------------
# Calling and judging
# ---------------------------------------------------------------------------------------------

class Hang(Exception):
    pass


def _alarm(signum, frame):
    raise Hang()


def call(fn, kwargs, limit=TIME_LIMIT):
    """Call ``fn(**kwargs)`` under a time limit; returns ("ok", result) or ("raised", exc)."""
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(limit)
    try:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            with np.errstate(all="ignore"):
                return "ok", fn(**kwargs)
    except Hang as e:
        return "hang", e
    except Exception as e:  # noqa: BLE001 -- every exception is judged below
        return "raised", e
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, old)


def _leaves(x, depth=0):
    """Every array / number inside a result (tuples, lists, dicts, dataclasses, NamedTuples)."""
    if depth > 4:
        return
    if isinstance(x, (np.ndarray, numbers.Number)) and not isinstance(x, bool):
        yield x
    elif isinstance(x, dict):
        for k in x:
            yield from _leaves(x[k], depth + 1)
    elif isinstance(x, (list, tuple)):
        for v in x[:50]:
            yield from _leaves(v, depth + 1)
    elif dataclasses.is_dataclass(x) and not isinstance(x, type):
        for f in dataclasses.fields(x):
            yield from _leaves(getattr(x, f.name), depth + 1)


def _signature(x, depth=0):
    """The shape structure of a result: array shapes, tuple lengths."""
    if depth > 4:
        return "..."
    if isinstance(x, np.ndarray):
        return ("array", x.shape)
    if isinstance(x, (list, tuple)) and not (isinstance(x, list) and len(x) > 50):
        return (type(x).__name__, tuple(_signature(v, depth + 1) for v in x))
    if dataclasses.is_dataclass(x) and not isinstance(x, type):
        return (type(x).__name__, tuple(_signature(getattr(x, f.name), depth + 1)
                                        for f in dataclasses.fields(x)))
    if isinstance(x, numbers.Number):
        return "number"
    return type(x).__name__


def non_finite(x):
    for leaf in _leaves(x):
        a = np.asarray(leaf)
        if a.dtype.kind in "fc" and not np.all(np.isfinite(a)):
            return True
    return False


INTERNAL_PATTERNS = ("could not be broadcast", "cannot be interpreted as an integer", "setting an array element",
                     "could not convert", "invalid literal", "only integer scalar", "unsupported operand",
                     "not supported between", "object of type", "is not subscriptable", "has no len",
                     "truth value of an array", "cannot reshape", "inhomogeneous", "must be real number, not",
                     "ufunc", "object is not iterable", "non-broadcastable", "got an unexpected keyword",
                     "dimension mismatch", "matmul: Input operand", "out of bounds", "too many indices",
                     "too many values to unpack", "not enough values to unpack")


def names(message, name):
    """Whether ``message`` names the argument: as a word, and for a one-letter name (``a``, ``x``, ``g``,
    easily matched by English) in the house form ``"a must ..."``, ``"a[0] ..."``, ``"a = ..."``."""
    if len(name) == 1:
        return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?: must|\[| =| \(|'s| of shape| and \w+ must|, shape)", message) is not None
    return re.search(rf"(?<![A-Za-z0-9_]){re.escape(name)}(?![A-Za-z0-9_])", message) is not None


def judge(status, payload, name, bad: Bad, valid_sig, runtime_ok=False):
    """``("ok", "")`` or ``(outcome, description)`` for one corrupted call."""
    if status == "hang":
        return "hang", f"no answer within {TIME_LIMIT} s"
    if status == "raised":
        e = payload
        msg = str(e)
        kind = type(e).__name__
        # A learner stopped by its divergence check (FloatingPointError) is the documented answer to a step
        # size, baseline or reward scale so large that the iterates blow up -- provided it names the argument.
        diverged = isinstance(e, FloatingPointError) and "diverged" in msg
        if isinstance(e, (ValueError, TypeError)) or diverged or (runtime_ok and isinstance(e, RuntimeError)):
            # numpy's and Python's own messages first: "setting an array element with a sequence" must not
            # pass for an argument named ``a`` because it contains the article "a"
            if isinstance(e, (IndexError, KeyError)) or any(p in msg for p in INTERNAL_PATTERNS):
                return "internal", f"{kind}: {msg[:160]}"
            if names(msg, name):
                return "ok", ""
            return "unnamed", f"{kind} not naming {name!r}: {msg[:160]}"
        return "internal", f"{kind}: {msg[:160]}"
    result = payload
    if bad.strict:
        return "silent", f"accepted, returned {_short(result)}"
    if non_finite(result):
        return "silent", f"non-finite result {_short(result)}"
    if valid_sig is not None and _signature(result) != valid_sig:
        return "silent", f"result of another shape: {_signature(result)} vs {valid_sig}"
    return "ok", ""


def _short(x):
    text = repr(x).replace("\n", " ")
    return text if len(text) <= 100 else text[:97] + "..."


def target(full, obj, owner, case: Case):
    """A fresh callable for one call: the function, the class, or a method of a fresh object."""
    if owner is None:
        return obj
    inst = case.obj()
    return getattr(inst, full.rsplit(".", 1)[1])


def valid_kwargs(case: Case):
    """The valid arguments; an ``rng`` given as a seed becomes a Generator (the seed is tried separately)."""
    kw = dict(case.args())
    for k, v in kw.items():
        if (k in RNG_NAMES or case.kinds.get(k) == "rng") and isinstance(v, int):
            kw[k] = np.random.default_rng(v)
    return kw


def run_case(full, obj, owner, case: Case, *, fixed=True):
    """All outcomes for one callable: list of (outcome, argument, bad label, description)."""
    results = []
    status, payload = call(target(full, obj, owner, case), valid_kwargs(case), VALID_TIME_LIMIT)
    if status != "ok":
        return [("valid-fails", "-", "valid arguments", f"{type(payload).__name__}: {str(payload)[:200]}")]
    valid_sig = _signature(payload)
    results.append(("ok", "-", "valid arguments", ""))
    kw0 = valid_kwargs(case)
    for name, value in kw0.items():
        if name in case.skip:
            continue
        if kind_of(name, value, case) == "rng":
            for good in (None, 0, np.random.default_rng(1)):
                kw = valid_kwargs(case)
                kw[name] = good
                s, p = call(target(full, obj, owner, case), kw)
                if s == "ok":
                    results.append(("ok", name, f"rng={good!r}", ""))
                else:
                    results.append(("rng-refused", name, f"rng={good!r}", f"{type(p).__name__}: {str(p)[:160]}"))
        if not fixed:
            continue
        for bad in bad_values(name, value, case):
            kw = valid_kwargs(case)
            kw[name] = bad.value
            s, p = call(target(full, obj, owner, case), kw)
            outcome, text = judge(s, p, name, bad, valid_sig, case.runtime_ok)
            results.append((outcome, name, bad.label, text))
    return results


# ---------------------------------------------------------------------------------------------
# Tests
# ---------------------------------------------------------------------------------------------

IDS = [full for full, _, _ in API]


def test_every_public_module_imports():
    assert not BROKEN, f"public modules that fail to import: {BROKEN}"


def test_every_public_module_has_all():
    assert not NO_ALL, f"public modules without __all__: {NO_ALL}"


def test_every_callable_has_a_case():
    missing = [full for full, _, _ in API if find_case(full) is None and not allowed(full)]
    assert not missing, "public callables without a case in tests/api_cases.py or an ALLOW entry:\n  " + \
        "\n  ".join(missing)


def test_no_stale_cases():
    """Every registry key matches an enumerated callable (catch renames)."""
    fulls = [full for full, _, _ in API]
    stale = [k for k in list(CASES) + list(ALLOW) if not any(matches(k, f) for f in fulls)]
    assert not stale, f"registry keys that match no public callable (renamed?): {stale}"


def _format(full, failures):
    lines = [f"{full}: {len(failures)} bad input(s) not handled"]
    for outcome, arg, label, text in failures:
        lines.append(f"  [{outcome}] {arg} = {label}: {text}")
    return "\n".join(lines)


@pytest.mark.parametrize("full", IDS)
def test_callable(full):
    entry = next((e for e in API if e[0] == full))
    key = find_case(full)
    if key is None:
        pytest.skip("allow-listed" if allowed(full) else "no case (see test_every_callable_has_a_case)")
    case = CASES[key]
    results = run_case(*entry, case)
    failures = [r for r in results if r[0] != "ok"]
    assert not failures, _format(full, failures)
    # further values of the same families, drawn by hypothesis
    kw0 = valid_kwargs(case)
    pairs = [(n, strategy_for(n, v, case)) for n, v in kw0.items() if n not in case.skip]
    pairs = [(n, s) for n, s in pairs if s is not None]
    if not pairs:
        return
    status, payload = call(target(*entry[:3], case), valid_kwargs(case))
    valid_sig = _signature(payload)

    @settings(max_examples=HYPOTHESIS_EXAMPLES, deadline=None, derandomize=True, database=None,
              suppress_health_check=list(HealthCheck))
    @given(data=st.data())
    def more(data):
        name, strat = data.draw(st.sampled_from(pairs), label="argument")
        bad = data.draw(strat, label="bad value")
        kw = valid_kwargs(case)
        kw[name] = bad.value
        s, p = call(target(*entry[:3], case), kw)
        outcome, text = judge(s, p, name, bad, valid_sig, case.runtime_ok)
        assert outcome == "ok", _format(full, [(outcome, name, bad.label, text)])
    more()


# --- environment episode rules ----------------------------------------------------------------

ENV_KEYS = sorted(api_cases.ENVS)


@pytest.mark.parametrize("key", ENV_KEYS)
def test_env_step_before_reset_and_after_end(key):
    from course_lib.envs.episode import ENDED, NOT_RESET
    make, action, batch = api_cases.ENVS[key]
    env = make()
    with pytest.raises(RuntimeError) as info:
        env.step(action())
    assert str(info.value) == NOT_RESET, f"{key}: step before reset said {info.value!r}"
    if batch:     # the batches' after-end rules differ by autoreset mode: their unit tests check each
        return
    env.reset(seed=0)
    for _ in range(10_000):
        _, _, terminated, truncated, _ = env.step(action())
        if terminated or truncated:
            break
    else:
        pytest.fail(f"{key}: no episode end within 10000 steps")
    for _ in range(2):
        with pytest.raises(RuntimeError) as info:
            env.step(action())
        assert str(info.value) == ENDED, f"{key}: step after the end said {info.value!r}"
    env.reset(seed=1)
    env.step(action())


# ---------------------------------------------------------------------------------------------
# Audit
# ---------------------------------------------------------------------------------------------

def audit(verbose=True):
    t0 = time.time()
    counts = {}
    per_callable = {}
    n_cases = 0
    for full, obj, owner in API:
        key = find_case(full)
        if key is None:
            outcome = "allow-listed" if allowed(full) else "no case"
            per_callable[full] = outcome
            counts[outcome] = counts.get(outcome, 0) + 1
            continue
        n_cases += 1
        t1 = time.time()
        try:
            res = run_case(full, obj, owner, CASES[key])
        except Exception as e:  # noqa: BLE001 -- a broken factory
            res = [("valid-fails", "-", "factory", f"{type(e).__name__}: {e}")]
        for outcome, arg, label, text in res:
            counts["calls " + outcome] = counts.get("calls " + outcome, 0) + 1
            if outcome != "ok" and verbose:
                print(f"{full} | {arg} = {label} | {outcome} | {text}")
        bad = sorted({r[0] for r in res if r[0] != "ok"})
        per_callable[full] = ",".join(bad) or "ok"
        if time.time() - t1 > 3 and verbose:
            print(f"  (slow: {full} {time.time() - t1:.1f} s)")
    print()
    print(f"modules without __all__: {NO_ALL}")
    print(f"modules failing to import: {BROKEN}")
    print(f"callables enumerated: {len(API)}; with a case: {n_cases}")
    by = {}
    for v in per_callable.values():
        for o in v.split(","):
            by[o] = by.get(o, 0) + 1
    print("callables by outcome (a callable counts once per kind of failure it shows):")
    for k in sorted(by):
        print(f"  {k:14s} {by[k]}")
    print("corrupted calls by outcome:")
    for k in sorted(counts):
        if k.startswith("calls"):
            print(f"  {k[6:]:14s} {counts[k]}")
    print(f"time {time.time() - t0:.0f} s")


if __name__ == "__main__":
    if "--audit" in sys.argv:
        audit(verbose="-q" not in sys.argv)
