"""Monte Carlo studies from Python: the same results for any thread count, any split into ranges,
and on a Dask cluster of worker processes."""

import numpy as np
import pytest

import rovbench
import rovbench.dask as rdask

# 20 s of the book's task keeps each sample near a millisecond; the properties tested do not depend
# on the duration.
STUDY = dict(samples=12, controllers=["pid-p", "backstepping"], seed=7, duration_s=20.0)


def same_bits(a, b):
    for key in ("index", "sample_seed", "drawn", "ok", "values"):
        assert a[key].dtype == b[key].dtype and a[key].shape == b[key].shape, key
        assert a[key].tobytes() == b[key].tobytes(), key
    assert a["reason"] == b["reason"]


def test_shapes_names_and_units():
    r = rovbench.montecarlo(**STUDY)
    assert r["values"].shape == (12, 2, len(r["metrics"]))
    assert r["drawn"].shape == (12, len(r["parameters"]))
    assert r["controllers"] == ["pid-p", "backstepping"]
    assert len(r["parameters"]) == 13  # the default: every nonzero added-mass and damping entry
    assert r["ok"].all()
    # +-30 % uniform around the nominal 20.392 kg of X_udot.
    u = r["drawn"][:, r["parameters"].index("added_mass.u")]
    assert ((u >= 0.7 * 20.392 - 1e-9) & (u <= 1.3 * 20.392 + 1e-9)).all()
    assert list(r["sample_seed"]) == [rovbench.sample_seed(7, i) for i in range(12)]


def test_threads_and_ranges_do_not_change_a_bit():
    one = rovbench.montecarlo(threads=1, **STUDY)
    same_bits(one, rovbench.montecarlo(threads=3, **STUDY))
    parts = [rovbench.montecarlo(first=a, last=b, **STUDY) for a, b in [(5, 12), (0, 5)]]
    same_bits(one, rdask.concatenate(parts))


def test_batch_sizes_change_no_bit_and_agree_with_the_scalar_loop():
    auto = rovbench.montecarlo(**STUDY)
    same_bits(auto, rovbench.montecarlo(batch=5, **STUDY))
    off = rovbench.montecarlo(batch="off", **STUDY)
    assert (off["ok"] == auto["ok"]).all()
    # The batched loop's vector sin/cos and operation order differ from the scalar loop's in the last
    # bits; the stable PID-P and backstepping loops on the book's task keep that near 1e-14.
    np.testing.assert_allclose(auto["values"], off["values"], rtol=1e-10, atol=1e-12)
    with pytest.raises(rovbench.InputError, match="batch"):
        rovbench.montecarlo(samples=2, batch="fast")
    with pytest.raises(rovbench.InputError, match="batch"):
        rovbench.montecarlo(samples=2, batch=0)


def test_a_failing_sample_is_recorded_and_the_others_complete():
    # A plain normal with a 100 % spread draws negative added mass in some samples: those are
    # rejected with a reason, the rest run.
    spec = "added_mass.u: {relative_normal: 1.0}\n"
    r = rovbench.montecarlo(samples=20, duration_s=5.0, uncertainty_yaml=spec)
    failed = ~r["ok"][:, 0]
    assert 0 < failed.sum() < 20
    assert all("added_mass.u" in r["reason"][i][0] for i in np.flatnonzero(failed))
    assert np.isnan(r["values"][failed]).all()
    assert np.isfinite(r["values"][~failed][:, 0, r["metrics"].index("x_iae")]).all()


def test_bad_arguments_raise_input_error_with_the_message():
    with pytest.raises(rovbench.InputError, match="warp-drive"):
        rovbench.montecarlo(samples=2, controllers=["warp-drive"])
    with pytest.raises(rovbench.InputError, match="uncertainty_yaml"):
        rovbench.montecarlo(samples=2, uncertainty_yaml="added_mass: {bogus_uniform: 1}\n")
    with pytest.raises(ValueError, match="not followed"):
        rdask.concatenate([rovbench.montecarlo(first=0, last=2, **STUDY), rovbench.montecarlo(first=3, last=4, **STUDY)])


def test_a_dask_cluster_gives_the_local_result():
    distributed = pytest.importorskip("distributed")
    local = rovbench.montecarlo(threads=2, **STUDY)
    with distributed.LocalCluster(
        n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None, silence_logs=40
    ) as cluster, distributed.Client(cluster) as client:
        remote = rdask.run_montecarlo(client, chunk=5, **STUDY)  # uneven chunks: 5 + 5 + 2
    same_bits(local, remote)
    assert remote["first"] == 0 and remote["last"] == 12
