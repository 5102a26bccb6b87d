"""The command line's progress bar: tqdm behind the plain progress(done, total) callback."""

import io

from studies.progress import ProgressBar


def test_quiet_on_a_stream_that_is_not_a_terminal():
    out = io.StringIO()
    bar = ProgressBar("build", stream=out)
    for done in range(5):
        bar(done, 4)
    assert out.getvalue() == ""


def test_draws_counts_and_closes_at_the_total():
    out = io.StringIO()
    bar = ProgressBar("build 16 cells", stream=out, disable=False, interval=0.0)
    bar(0, 4)
    bar(2, 4)
    assert bar._bar is not None and bar._bar.n == 2
    bar(4, 4)
    text = out.getvalue()
    assert "build 16 cells" in text and "4/4" in text and "100%" in text
    assert bar._bar is None  # closed at the total


def test_resumed_work_is_the_initial_count_and_a_new_total_is_followed():
    out = io.StringIO()
    bar = ProgressBar("resume", stream=out, disable=False, interval=0.0)
    bar(30, 40)
    assert bar._bar.initial == 30 and bar._bar.n == 30
    bar(31, 50)
    assert bar._bar.total == 50 and bar._bar.n == 31
    bar(50, 50)
    assert "50/50" in out.getvalue()
