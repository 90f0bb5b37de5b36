"""A physical case: gear pair, operating point, errors and modelling options; the bridge to the dimensionless Model.

    Case.to_model() -> Model   κ_i = k_i/k_mean and φ_i from the Fourier series of k (Eq. 8), F from Eq. (3),
                               ψ from the coast-side geometry, ē from Table 3/4 style harmonics or generated errors.

The TOML schema (presets/README.md) is `Case.from_dict` / `Case.to_dict`; `to_toml` round-trips exactly.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field
from functools import lru_cache

from .manufacturing.tolerance import GearTolerance
from .gears.geometry import Gear
from .gears.pair import GearPair
from .gears.relief import Relief
from .gears.stiffness import MeshStiffness, StiffnessOptions, mesh_stiffness
from .model import Model, from_physical
from .validation import InputError, in_range, integer, no_unknown_keys, real

ERROR_SOURCES = ("table", "generated")
# How generated errors excite the solver: the paper's mesh harmonics (N_e = 1) or every line of the hunting cycle
# (the shaft-order sidebands too, N_e = lcm(Z1, Z2)). A case that does not say (None) gets its entry point's
# default: the whole spectrum in the CLI, the Monte Carlo and the dashboard, the mesh harmonics in Case.to_model().
ERROR_SPECTRA = ("mesh", "full")
# Which mesh position the phases of an error table are referred to (u = 0 of Eq. 9's time): spurdyn's stiffness
# origin (a pinion flank crosses T1), the start of contact A (where a tooth pair's combined error begins), or the
# pitch point. The paper does not state the origin of Table 3/4's phases against its stiffness's.
TABLE_ORIGINS = ("stiffness_origin", "start_of_contact", "pitch_point")
GEAR_FIELDS = {f.name for f in dataclasses.fields(Gear)} - {"relief"}


def _prefixed(prefix: str, err: InputError) -> InputError:
    """The same error with its field put under `prefix` (pinion.tip_diameter_m)."""
    text = str(err)
    rest = text[len(err.field) + 1:] if text.startswith(err.field) else text
    field_name = err.field if err.field.startswith(prefix + ".") else f"{prefix}.{err.field}"
    return InputError(field_name, rest)


@dataclass(frozen=True)
class Case:
    """Everything that defines one physical simulation (SI units). Validated; immutable; hashable."""

    name: str
    pair: GearPair
    torque_Nm: float  # pinion torque T_g1
    damping_ratio: float  # ζ
    errors_enabled: bool = True
    error_source: str = "table"  # "table": error_table; "generated": solver.manufacturing.generate from tolerance + seed
    error_table: tuple[tuple[float, float], ...] = ()  # (E_j/2b, γ_j rad), mesh harmonics (Tables 3, 4)
    error_table_origin: str = "stiffness_origin"  # TABLE_ORIGINS: the time origin of error_table's phases
    tolerance: tuple[GearTolerance, GearTolerance] | None = None  # (pinion, gear) K-chart allowances
    seed: int = 0  # of the generated errors
    n_error_harmonics: int = 4  # mesh harmonics kept from the generated errors (the paper: 4)
    error_spectrum: str | None = None  # ERROR_SPECTRA, generated errors only; None: the entry point's default
    smoothing_alpha_per_m: float | None = None  # α of Eq. (6) (1/m); None = exact dead zone
    stiffness_options: StiffnessOptions = field(default_factory=StiffnessOptions)
    backside_phase_rad: float | None = None  # ψ override; None = derived from the coast-side geometry
    description: str = ""

    def __post_init__(self):
        set_ = lambda k, v: object.__setattr__(self, k, v)  # noqa: E731
        if not isinstance(self.name, str) or not self.name:
            raise InputError("name", f"must be a non-empty string, got {self.name!r}")
        if not isinstance(self.description, str):
            raise InputError("description", f"must be a string, got {self.description!r}")
        if not isinstance(self.pair, GearPair):
            raise InputError("pair", f"must be a GearPair, got {type(self.pair).__name__}")
        set_("torque_Nm", in_range("torque_Nm", self.torque_Nm, lo=0.0, lo_open=True, hi=1e6, unit="N m"))
        set_("damping_ratio", in_range("damping_ratio", self.damping_ratio, lo=0.0, hi=10.0))
        if not isinstance(self.errors_enabled, bool):
            raise InputError("errors.enabled", f"must be true or false, got {self.errors_enabled!r}")
        if self.error_source not in ERROR_SOURCES:
            raise InputError("errors.source", f"must be one of {ERROR_SOURCES}, got {self.error_source!r}")
        table = []
        try:
            rows = [tuple(r) for r in self.error_table]
        except TypeError:
            raise InputError("errors.table", f"must be a list of [E_j, gamma_j] pairs, got {self.error_table!r}") from None
        for i, row in enumerate(rows):
            if len(row) != 2:
                raise InputError(f"errors.table[{i}]", f"must be [E_j (1/2b), gamma_j (rad)], got {list(row)!r}")
            table.append((in_range(f"errors.table[{i}] amplitude", row[0], lo=0.0, hi=100.0),
                          real(f"errors.table[{i}] phase", row[1])))
        set_("error_table", tuple(table))
        if self.error_table_origin not in TABLE_ORIGINS:
            raise InputError("errors.table_origin", f"must be one of {TABLE_ORIGINS}, got {self.error_table_origin!r}")
        if self.tolerance is not None:
            tol = tuple(self.tolerance)
            if len(tol) != 2 or not all(isinstance(t, GearTolerance) for t in tol):
                raise InputError("tolerance", "must be (GearTolerance of the pinion, of the gear)")
            set_("tolerance", tol)
        set_("seed", integer("errors.seed", self.seed, lo=0, hi=2**63 - 1))
        set_("n_error_harmonics", integer("errors.n_harmonics", self.n_error_harmonics, lo=1, hi=64))
        if self.error_spectrum is not None and self.error_spectrum not in ERROR_SPECTRA:
            raise InputError("errors.spectrum", f"must be one of {ERROR_SPECTRA}, got {self.error_spectrum!r}")
        if self.smoothing_alpha_per_m is not None:
            set_("smoothing_alpha_per_m", in_range("operating.smoothing_alpha_per_m", self.smoothing_alpha_per_m,
                                                   lo=0.0, lo_open=True, unit="1/m"))
        if not isinstance(self.stiffness_options, StiffnessOptions):
            raise InputError("stiffness", "must be a StiffnessOptions")
        if self.backside_phase_rad is not None:
            set_("backside_phase_rad", real("operating.backside_phase_rad", self.backside_phase_rad))
        if self.errors_enabled and self.error_source == "generated" and self.tolerance is None:
            raise InputError("tolerance", "is required for generated errors (errors.source = \"generated\")")

    # --- derived ---
    def replace(self, **changes) -> "Case":
        """A copy with fields changed (validated again). Unknown field names are errors."""
        unknown = sorted(set(changes) - {f.name for f in dataclasses.fields(self)})
        if unknown:
            raise InputError(unknown[0], "is not a Case field")
        return dataclasses.replace(self, **changes)

    def stiffness(self) -> MeshStiffness:
        """k(θ), STE(θ) and the summary figures at this torque (geometry tabulation cached)."""
        return mesh_stiffness(self.pair, self.torque_Nm, self.stiffness_options)

    def error_harmonics(self, *, full_spectrum: bool = False) -> tuple[tuple[tuple[float, float], ...], int]:
        """((E_j/2b, γ_j), ...) and the error period in mesh cycles N_e, or ((), 1) without errors.

        full_spectrum (generated errors only): every line of the hunting cycle, N_e = lcm(Z1, Z2)
        (ErrorSet.model_error); otherwise the n_error_harmonics mesh harmonics, N_e = 1 (the paper's reduction)."""
        if not self.errors_enabled:
            return (), 1
        if self.error_source == "table":
            return table_on_stiffness_origin(self.pair, self.error_table, self.error_table_origin), 1
        return _generated(self.pair, self.tolerance, self.seed, self.n_error_harmonics, full_spectrum)

    def full_spectrum(self, default: bool) -> bool:
        """Whether generated errors excite with the whole hunting-cycle spectrum: error_spectrum, else `default`
        (the entry point's)."""
        return default if self.error_spectrum is None else self.error_spectrum == "full"

    def to_model(self, stiffness: MeshStiffness | None = None, *, full_spectrum: bool | None = None) -> Model:
        """The dimensionless model of the solver core (Eq. 1-8); `stiffness` replaces self.stiffness() (e.g. the
        finite-element method's result for the same pair and torque); full_spectrum: see error_harmonics (None:
        the case's error_spectrum, else the mesh harmonics; the CLI passes True for generated errors unless the
        case or --mesh-harmonics-only says otherwise; the solver runs it at the cost of a few harmonics,
        solver/hunting.py)."""
        st = stiffness or self.stiffness()
        full = self.full_spectrum(False) if full_spectrum is None else full_spectrum
        err, n_e = self.error_harmonics(full_spectrum=full)
        two_b = self.pair.backlash_loa_m
        psi = st.backside_phase if self.backside_phase_rad is None else self.backside_phase_rad
        try:
            return self._from_physical(st, err, n_e, two_b, psi)
        except InputError as e:
            if e.field != "stiffness":
                raise
            # the truncated Fourier series of k dips below zero: at very low load with relief k = F/STE (Eq. 7)
            # becomes a narrow spike pattern that a few harmonics cannot follow
            raise InputError("torque_Nm", f"is too low for this gear pair with {len(st.harmonics)} stiffness "
                             f"harmonics: k = F/STE falls to {st.k_min / st.k_mean:.1%} of its mean and the series "
                             f"goes negative ({e}); raise the torque or stiffness.n_harmonics") from None

    def _from_physical(self, st, err, n_e, two_b, psi) -> Model:
        p, g = self.pair.pinion, self.pair.gear
        return from_physical(
            base_diameters_m=(2 * p.base_radius_m, 2 * g.base_radius_m),
            inertias_kg_m2=(p.inertia_kg_m2, g.inertia_kg_m2), pinion_torque_Nm=self.torque_Nm,
            mean_stiffness_N_m=st.k_mean, backlash_m=two_b, damping_ratio=self.damping_ratio,
            stiffness_harmonics_N_m=st.harmonics, error_harmonics_m=tuple((e * two_b, gam) for e, gam in err),
            backside_phase=psi, error_period_mesh_cycles=n_e, pinion_teeth=p.teeth,
            smoothing_alpha_per_m=self.smoothing_alpha_per_m, name=self.name)

    # --- serialisation (the preset TOML schema) ---
    def to_dict(self) -> dict:
        def gear_dict(gear: Gear, tol: GearTolerance | None) -> dict:
            d = {k: getattr(gear, k) for k in ("teeth", "module_m", "pressure_angle_deg", "profile_shift",
                                                "tooth_thickness_m", "tip_diameter_m", "root_diameter_m",
                                                "rack_tip_radius_m", "bore_diameter_m", "face_width_m",
                                                "youngs_modulus_Pa", "poisson_ratio", "mass_kg", "inertia_kg_m2")
                 if getattr(gear, k) is not None}
            d["relief"] = dataclasses.asdict(gear.relief)
            if tol is not None:
                d["tolerance"] = dataclasses.asdict(tol)
            return d

        operating = {"torque_Nm": self.torque_Nm, "damping_ratio": self.damping_ratio}
        if self.smoothing_alpha_per_m is not None:
            operating["smoothing_alpha_per_m"] = self.smoothing_alpha_per_m
        if self.backside_phase_rad is not None:
            operating["backside_phase_rad"] = self.backside_phase_rad
        pair = {}
        if self.pair.centre_distance_m is not None:
            pair["centre_distance_m"] = self.pair.centre_distance_m
        else:
            pair["backlash_m"] = self.pair.backlash_m
        tol = self.tolerance or (None, None)
        return {
            "name": self.name, "description": self.description, "operating": operating, "pair": pair,
            "pinion": gear_dict(self.pair.pinion, tol[0]), "gear": gear_dict(self.pair.gear, tol[1]),
            "errors": {"enabled": self.errors_enabled, "source": self.error_source,
                       "table": [list(r) for r in self.error_table], "seed": self.seed,
                       "n_harmonics": self.n_error_harmonics,
                       **({"spectrum": self.error_spectrum} if self.error_spectrum is not None else {}),
                       **({"table_origin": self.error_table_origin}
                          if self.error_table_origin != "stiffness_origin" else {})},
            "stiffness": self.stiffness_options.to_dict(),
        }

    def to_toml(self) -> str:
        import tomli_w

        head = f"# spurdyn case {self.name!r} (schema: presets/README.md)\n"
        return head + tomli_w.dumps(self.to_dict())

    @classmethod
    def from_dict(cls, d: dict) -> "Case":
        """Build from the TOML schema; every field validated, unknown fields are errors (InputError names them)."""
        if not isinstance(d, dict):
            raise InputError("case", "must be a table")
        no_unknown_keys("", d, {"name", "description", "operating", "pair", "pinion", "gear", "errors", "stiffness"})
        for required in ("name", "operating", "pair", "pinion", "gear"):
            if required not in d:
                raise InputError(required, "is required")
        op = _table(d, "operating")
        no_unknown_keys("operating", op, {"torque_Nm", "damping_ratio", "smoothing_alpha_per_m", "backside_phase_rad"})
        for required in ("torque_Nm", "damping_ratio"):
            if required not in op:
                raise InputError(f"operating.{required}", "is required")
        gears, tols = [], []
        for which in ("pinion", "gear"):
            gd = dict(_table(d, which))
            no_unknown_keys(which, gd, GEAR_FIELDS | {"relief", "tolerance"})
            relief_d = _table(gd, "relief", prefix=which) if "relief" in gd else {}
            tol_d = _table(gd, "tolerance", prefix=which) if "tolerance" in gd else None
            gd.pop("relief", None)
            gd.pop("tolerance", None)
            try:
                no_unknown_keys("relief", relief_d, {f.name for f in dataclasses.fields(Relief)})
                relief = Relief(**relief_d)
            except InputError as err:
                raise _prefixed(which, err) from None
            except TypeError as err:
                raise InputError(f"{which}.relief", f"is malformed: {err}") from None
            try:
                for required in sorted(GEAR_FIELDS - {"profile_shift", "tooth_thickness_m"}):
                    if required not in gd:
                        raise InputError(required, "is required")
                gears.append(Gear(**gd, relief=relief))
            except InputError as err:
                raise _prefixed(which, err) from None
            if tol_d is not None:
                try:
                    no_unknown_keys("tolerance", tol_d, {"involute_tolerance_m", "relief_tolerance_m"})
                    for required in ("involute_tolerance_m", "relief_tolerance_m"):
                        if required not in tol_d:
                            raise InputError(f"tolerance.{required}", "is required")
                    tols.append(GearTolerance(**tol_d))
                except InputError as err:
                    raise _prefixed(which, err) from None
        if len(tols) == 1:
            raise InputError("gear.tolerance" if tols and "tolerance" in d["pinion"] else "pinion.tolerance",
                             "must be given for both gears or neither")
        pd = _table(d, "pair")
        no_unknown_keys("pair", pd, {"centre_distance_m", "backlash_m"})
        try:
            pair = GearPair(gears[0], gears[1], **pd)
        except InputError as err:
            raise _prefixed("pair", err) if err.field in ("centre_distance_m", "backlash_m") else err from None
        er = _table(d, "errors") if "errors" in d else {}
        no_unknown_keys("errors", er, {"enabled", "source", "table", "table_origin", "seed", "n_harmonics",
                                       "spectrum"})
        st = _table(d, "stiffness") if "stiffness" in d else {}
        return cls(name=d["name"], description=d.get("description", ""), pair=pair, torque_Nm=op["torque_Nm"],
                   damping_ratio=op["damping_ratio"], errors_enabled=er.get("enabled", True),
                   error_source=er.get("source", "table"), error_table=er.get("table", ()),
                   error_table_origin=er.get("table_origin", "stiffness_origin"),
                   tolerance=tuple(tols) if tols else None, seed=er.get("seed", 0),
                   n_error_harmonics=er.get("n_harmonics", 4), error_spectrum=er.get("spectrum"),
                   smoothing_alpha_per_m=op.get("smoothing_alpha_per_m"),
                   stiffness_options=StiffnessOptions.from_dict(st), backside_phase_rad=op.get("backside_phase_rad"))


def table_origin_cycles(pair: GearPair, origin: str) -> float:
    """u_0: the mesh position (cycles, spurdyn's stiffness origin u = 0 when a pinion flank crosses T1) of `origin`."""
    if origin == "start_of_contact":
        return (pair.path_start_m / pair.base_pitch_m) % 1.0
    if origin == "pitch_point":
        return (pair.pitch_point_m / pair.base_pitch_m) % 1.0
    return 0.0


def table_on_stiffness_origin(pair: GearPair, table, origin: str):
    """An error table whose time starts at mesh position u_0, re-referred to u = 0:
    Σ E_j cos(2πj(u − u_0) − γ_j) = Σ E_j cos(2πju − (γ_j + 2πj u_0))."""
    u0 = table_origin_cycles(pair, origin)
    return tuple((e, g + 2.0 * math.pi * (j + 1) * u0) for j, (e, g) in enumerate(table))


def _table(d: dict, key: str, *, prefix: str = "") -> dict:
    value = d[key]
    name = f"{prefix}.{key}" if prefix else key
    if not isinstance(value, dict):
        raise InputError(name, f"must be a table, got {value!r}")
    return value


@lru_cache(maxsize=32)
def _generated(pair: GearPair, tolerance, seed: int, n_harmonics: int, full_spectrum: bool = False):
    try:
        from .manufacturing.generate import ErrorOptions, generate_errors
    except ImportError as err:  # the generator is another module of the project; say so clearly if it is missing
        raise InputError("errors.source", f"\"generated\" needs solver.manufacturing.generate, which is not available "
                         f"({err}); use \"table\"") from None
    es = generate_errors(pair, tolerance, seed, options=ErrorOptions(harmonics=n_harmonics))
    return es.model_error(full_spectrum=full_spectrum)


def physical_summary(case: Case) -> dict:
    """A compact description for listings (`python -m solver presets`)."""
    pr = case.pair
    relief = "relief" if (pr.pinion.relief.is_modified or pr.gear.relief.is_modified) else "no relief"
    errs = "no errors" if not case.errors_enabled else f"errors: {case.error_source}"
    return {"teeth": (pr.pinion.teeth, pr.gear.teeth), "torque_Nm": case.torque_Nm, "relief": relief,
            "errors": errs, "contact_ratio": pr.contact_ratio, "backlash_m": pr.backlash_loa_m,
            "module_mm": pr.pinion.module_m * 1e3, "damping_ratio": case.damping_ratio}

