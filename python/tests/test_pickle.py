"""Configurations pickle (for Ray / Dask workers) and the copies give bit-identical results."""

import pickle

import numpy as np

import tirelab


def test_truck_round_trip_is_bit_identical():
    for t in (
        tirelab.Truck.builtin("mixed"),
        tirelab.Truck.builtin("pneumatic", payload_kg=1200.0),
        tirelab.Truck.from_files(tire="solid", damping=1733.3),
    ):
        c = pickle.loads(pickle.dumps(t))
        assert repr(c) == repr(t)
        assert c.tire_toml() == t.tire_toml() and c.vehicle_toml() == t.vehicle_toml()
        a, b = t.sweep("4:12:4"), c.sweep("4:12:4")
        assert a["gamma_rms_ms2"].tolist() == b["gamma_rms_ms2"].tolist()
        assert a["en13059"] == b["en13059"]


def test_a_designed_truck_with_arbitrary_coefficients_round_trips_exactly(cubic_study):
    # Optimum-like coefficients are not round numbers: the SI form keeps every bit.
    p = tirelab.Problem.from_study(cubic_study)
    t = p.truck(np.full(p.dim, 1.0 / 3.0))
    c = pickle.loads(pickle.dumps(t))
    assert c.sweep("5,10")["gamma_rms_ms2"].tolist() == t.sweep("5,10")["gamma_rms_ms2"].tolist()


def test_truck_with_effects_round_trips(tmp_path):
    m = tmp_path / "model.toml"
    m.write_text(
        'tire = "pneumatic"\n\n[[effects]]\nname = "mast-mode"\nmass_kg = 300\n'
        "freq_hz = 6\ndamping_ratio = 0.05\nposition_m = 1.0\n"
    )
    t = tirelab.Truck.from_files(model=m)
    c = pickle.loads(pickle.dumps(t))
    assert c.effects == t.effects and len(t.effects) == 1
    assert c.simulate(8.0)["gamma_rms_ms2"] == t.simulate(8.0)["gamma_rms_ms2"]


def test_problem_round_trip(cubic_study):
    p = tirelab.Problem.from_study(cubic_study).with_payload(800.0).with_objective("max")
    c = pickle.loads(pickle.dumps(p))
    assert (c.study, c.run, c.objective, c.names) == (p.study, p.run, "max", p.names)
    x = np.random.default_rng(5).random((3, p.dim))
    a, b = p.evaluate(x), c.evaluate(x)
    assert a["objective"].tolist() == b["objective"].tolist()
    assert a["projected"].tolist() == b["projected"].tolist()


def test_a_process_pool_worker_gives_the_same_numbers(cubic_study):
    # What Ray / Dask do: ship the configuration to another process and run it there.
    from concurrent.futures import ProcessPoolExecutor
    import multiprocessing as mp

    t = tirelab.Truck.builtin("solid", payload_kg=500.0)
    with ProcessPoolExecutor(1, mp_context=mp.get_context("spawn")) as ex:
        remote = ex.submit(_mean, t).result()
    assert remote == _mean(t)


def _mean(t):
    return t.sweep("3:15:4")["mean_gamma_rms_ms2"]
