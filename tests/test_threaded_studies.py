"""Studies from threads: two ``montecarlo(out=...)`` in two threads both complete and write
their figures, five times in a row.

What was seen: 5 of 6 such pairs failed with a matplotlib ParseException while writing the
figures, after every run was computed: the figures were drawn through pyplot, whose state
(current figure, font cache, mathtext parser) is shared by all threads.
"""

from __future__ import annotations

import threading

from msrm_sym.analysis.studies import montecarlo


def test_two_studies_in_two_threads_both_complete_five_times(tmp_path):
    for attempt in range(5):
        errors: list[BaseException] = []

        def study(k: int, attempt: int, errors: list) -> None:
            try:
                montecarlo(runs=3, controllers=("absm", "pd"), duration=0.2, seed=k,
                           workers=1, progress=False, lanes=1,
                           out=tmp_path / f"{attempt}-{k}")
            except BaseException as exc:  # noqa: BLE001 - reported below
                errors.append(exc)

        threads = [threading.Thread(target=study, args=(k, attempt, errors))
                   for k in range(2)]
        for t in threads:
            t.start()
        for t in threads:
            t.join()
        assert not errors, f"attempt {attempt}: {errors!r}"
        for k in range(2):
            out = tmp_path / f"{attempt}-{k}"
            for name in ("runs.csv", "montecarlo.json", "montecarlo_iae.png",
                         "montecarlo_controllers.png"):
                assert (out / name).stat().st_size > 0, (attempt, k, name)
