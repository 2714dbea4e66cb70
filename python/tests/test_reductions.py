"""veloce_rt.reductions: the figures' decimation, RMS and moving mean against their plain numpy
definitions."""

from __future__ import annotations

import math

import numpy as np
import pytest

from veloce_rt import plots, reductions


def _naive_moving_mean(y: np.ndarray, window: int) -> np.ndarray:
    half, n = window // 2, len(y)
    return np.array([np.mean(np.asarray(y[max(0, i - half) : min(n, i + window - half)], dtype=np.float64)) for i in range(n)])


@pytest.mark.parametrize("n, window", [(50, 7), (50, 8), (9, 9), (1000, 100)])
def test_moving_mean_is_the_centred_mean_shorter_at_the_ends(n, window):
    y = np.random.default_rng(n).standard_normal(n).astype(np.float32)
    np.testing.assert_allclose(reductions.moving_mean(y, window), _naive_moving_mean(y, window), rtol=1e-9, atol=1e-12)


def test_moving_mean_of_a_window_of_one_or_of_a_short_series_is_the_series():
    y = np.arange(5.0)
    assert reductions.moving_mean(y, 1) is y and reductions.moving_mean(y, 6) is y


def test_rms_of_is_the_float64_rms_of_the_rows_and_nan_when_empty():
    y = np.random.default_rng(1).standard_normal(200_003).astype(np.float32)
    expected = math.sqrt(float(np.mean(np.square(y.astype(np.float64)))))
    assert reductions.rms_of(y, 0, len(y)) == pytest.approx(expected, rel=1e-12)
    assert reductions.rms_of(y, 10, 20, chunk=3) == pytest.approx(math.sqrt(float(np.mean(np.square(y[10:20].astype(np.float64))))), rel=1e-12)
    assert math.isnan(reductions.rms_of(y, 5, 5))


def test_decimation_keeps_each_bins_min_and_max_in_order_and_the_tail():
    y = np.array([3.0, 1.0, 2.0, 0.0, 5.0, 4.0, 9.0])
    segs = [(0, 7, 3)]  # bins [0, 3) and [3, 6), then row 6
    assert reductions.kept_rows(y, segs).tolist() == [0, 1, 3, 4, 6]
    assert reductions.kept_rows(y, segs, ends=True).tolist() == [0, 2, 3, 5, 6]
    assert reductions.decimate(y, segs).tolist() == [3.0, 1.0, 0.0, 5.0, 9.0]
    assert reductions.kept_rows(y, [(0, 0, 1)]).tolist() == []


def test_segments_bin_the_window_finer():
    t = np.arange(10_000) / 1000.0  # 10 s
    assert reductions.segments(t, None, 20_000) == [(0, 10_000, 1)]  # short enough: every row
    (a0, a1, k_out), (b0, b1, k_in), (c0, c1, k_after) = reductions.segments(t, (4.0, 5.0), 100)
    assert (a0, a1, b0, b1, c0, c1) == (0, 4000, 4000, 5001, 5001, 10_000)
    assert k_out == k_after == 200 and k_in == math.ceil(2 * 1001 / 100)


def test_envelope_keeps_every_extreme_at_its_own_time():
    t = np.arange(100_000) * 1e-4
    y = np.sin(t * 7.0)
    y[12_345], y[67_890] = 5.0, -5.0
    te, ye = reductions.envelope(t, y, max_points=1000)
    assert len(te) <= 1002 and np.all(np.diff(te) > 0)
    assert ye.max() == 5.0 and ye.min() == -5.0
    np.testing.assert_array_equal(ye, y[np.searchsorted(t, te)])
    short_t, short_y = t[:10], y[:10]
    te, ye = reductions.envelope(short_t, short_y)
    assert te is short_t and ye is short_y  # short enough: as it is


def test_stride_keeps_real_samples_between_points_and_twice_as_many():
    y = np.arange(10_001)
    kept = reductions.stride(y, 1000)
    assert kept.tolist() == y[::10].tolist() and 1000 <= len(kept) <= 2000
    assert reductions.stride(y[:5], 1000).tolist() == [0, 1, 2, 3, 4]


def test_plots_draws_through_the_reductions():
    assert plots.envelope is reductions.envelope and plots.moving_mean is reductions.moving_mean
    assert plots.MAX_POINTS == reductions.MAX_POINTS
