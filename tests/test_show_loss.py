"""`faf-sim show-loss`: the loss-log picture and its refusals."""

from __future__ import annotations

import cv2
import pytest

from faf_sim.cli import main
from faf_sim.eval.loss_plot import HEIGHT, WIDTH, loss_image, read_loss_log, smooth


def write_log(path, losses):
    path.parent.mkdir(parents=True, exist_ok=True)
    rows = [f"{10 * (i + 1)},{v},0.001,100.0,{i}.0" for i, v in enumerate(losses)]
    path.write_text("step,loss,lr,samples_per_s,elapsed_s\n" + "\n".join(rows) + "\n")
    return path


def test_smooth_is_a_running_mean():
    assert smooth([1.0, 3.0, 5.0, 7.0], 2) == [1.0, 2.0, 4.0, 6.0]


def test_show_loss_draws_every_run(tmp_path, capsys):
    a = write_log(tmp_path / "a" / "loss.csv", [1.0 / (i + 1) for i in range(100)])
    b = write_log(tmp_path / "b.csv", [0.5] * 50 + [5.0] * 50)
    out = tmp_path / "pics" / "loss.png"
    assert main(["show-loss", "--runs", f"{a.parent},{b}", "--out", str(out)]) == 0
    img = cv2.imread(str(out))
    assert img.shape == (HEIGHT, WIDTH, 3)
    # the two runs' colours (red for the first, blue for the second) are both drawn
    assert ((img[..., 2] > 180) & (img[..., 1] < 90) & (img[..., 0] < 90)).sum() > 100
    assert ((img[..., 0] > 170) & (img[..., 1] > 90) & (img[..., 2] < 60)).sum() > 100
    assert "wrote" in capsys.readouterr().out
    # --from-step: a closer look at the late rows (the first run's are dropped before 500)
    late = tmp_path / "late.png"
    assert (
        main(["show-loss", "--runs", f"{a.parent},{b}", "--out", str(late), "--from-step", "500"])
        == 0
    )
    assert cv2.imread(str(late)).shape == (HEIGHT, WIDTH, 3)
    assert not (cv2.imread(str(late)) == img).all()
    # a NaN row is left out of the line, not drawn at the axis
    assert loss_image({"x": [(10, float("nan")), (20, 0.1), (30, 0.05)]}).shape[:2] == (
        HEIGHT,
        WIDTH,
    )


def test_show_loss_refusals(tmp_path, capsys):
    good = write_log(tmp_path / "run" / "loss.csv", [1.0, 0.5])
    (tmp_path / "empty").mkdir()
    bad = tmp_path / "bad.csv"
    bad.write_text("a,b\n1,2\n")
    cases = {
        str(tmp_path / "none"): "no such run directory",
        str(tmp_path / "empty"): "has no loss.csv",
        str(bad): "not a training loss log",
    }
    for runs, message in cases.items():
        assert main(["show-loss", "--runs", runs, "--out", str(tmp_path / "x.png")]) == 2
        assert message in capsys.readouterr().err
    argv = ["show-loss", "--runs", f"{good.parent},{good}", "--out", str(tmp_path / "x.png")]
    assert main(argv) == 2
    assert "labelled 'run'" in capsys.readouterr().err
    assert main(argv + ["--labels", "one"]) == 2
    assert "1 labels for 2 runs" in capsys.readouterr().err
    assert main(["show-loss", "--runs", str(good.parent), "--from-step", "30"] + argv[-2:]) == 2
    assert "no rows from --from-step 30 on" in capsys.readouterr().err
    with pytest.raises(ValueError, match="no rows"):
        read_loss_log(write_log(tmp_path / "new.csv", []))
