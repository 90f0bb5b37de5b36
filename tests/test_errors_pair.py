"""generate_errors on a real GearPair (Table 1): glue to solver.gears.geometry."""
import numpy as np
import pytest

from solver.manufacturing.generate import generate_errors, generate_errors_on_path
from solver.manufacturing.glue import kcharts_for_pair, path_for_pair
from solver.manufacturing.tolerance import GearTolerance
from solver.gears.geometry import Gear
from solver.gears.pair import GearPair
from solver.gears.relief import Relief
from solver.validation import InputError

TOL = (GearTolerance(8e-6, 20e-6), GearTolerance(8e-6, 20e-6))


def table1_pair(pinion_relief=None, gear_relief=None):
    common = dict(module_m=0.003, pressure_angle_deg=20.0, face_width_m=0.02, rack_tip_radius_m=0.0009,
                  bore_diameter_m=0.04, youngs_modulus_Pa=206e9, poisson_ratio=0.3)
    p = Gear(teeth=28, tip_diameter_m=0.0931, root_diameter_m=0.0791, mass_kg=0.72, inertia_kg_m2=0.0008,
             profile_shift=1.93 / 3, relief=pinion_relief or Relief("linear", 30.157, 16e-6, 23.471, 14.433, 16e-6),
             **common)
    g = Gear(teeth=43, tip_diameter_m=0.1397, root_diameter_m=0.1262, mass_kg=1.98, inertia_kg_m2=0.0048,
             profile_shift=2.75 / 3, relief=gear_relief or Relief("linear", 29.213, 18e-6, 25.208, 20.576, 18e-6),
             **common)
    return GearPair(pinion=p, gear=g, centre_distance_m=0.111)


def test_path_for_pair_follows_the_geometry():
    pair = table1_pair()
    path = path_for_pair(pair)
    assert path.contact_ratio == pytest.approx(pair.contact_ratio)
    assert path.active_roll_deg()[0] == pytest.approx((pair.sap_roll_deg[0], pair.eap_roll_deg[0]))
    assert path.active_roll_deg()[1] == pytest.approx((pair.sap_roll_deg[1], pair.eap_roll_deg[1]))
    assert path.backlash_m == pytest.approx(pair.backlash_loa_m)


def test_generate_errors_on_a_pair():
    pair = table1_pair()
    es = generate_errors(pair, TOL, 7)
    assert es.hunting_cycles == 1204 and len(es.harmonics) == 4
    same = generate_errors_on_path(path_for_pair(pair), (pair.pinion.relief, pair.gear.relief), TOL, 7)
    assert np.array_equal(es.composite_m, same.composite_m)
    # Table 1 over one seed: the composite error is a few µm to tens of µm, inside 2 × (Δ_t + relief)
    assert 1e-6 < es.rms_m < 2 * (20e-6 + 18e-6)
    d = es.to_dict()
    assert set(d) >= {"harmonics", "rms", "hunting_cycles", "composite", "profiles", "spectrum"}
    assert len(d["composite"]) == 12040 and len(d["profiles"]["gear"]["deviation_m"]) == 43


def test_root_relief_start_below_the_active_profile_is_rejected():
    # 19.0 deg is below the pinion's lowest point of contact (19.3 deg): that segment could never be in contact.
    pair = table1_pair(pinion_relief=Relief("linear", 30.157, 16e-6, 19.0, 14.433, 16e-6))
    with pytest.raises(InputError, match="^pinion.relief.root_start_roll_deg"):
        kcharts_for_pair(pair, TOL)


def test_root_start_above_tip_start_is_rejected():
    pair = table1_pair(gear_relief=Relief("linear", 25.0, 18e-6, 26.0, 20.576, 18e-6))
    with pytest.raises(InputError, match="^gear.relief.root_start_roll_deg"):
        generate_errors(pair, TOL, 1)


def test_bad_tolerances_argument():
    with pytest.raises(InputError, match=r"^tolerances\[1\]"):
        generate_errors(table1_pair(), (TOL[0], 8e-6), 1)
