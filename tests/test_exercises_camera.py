"""Notebook 08c's checker: the model solution, two typical wrong answers, a trivial one."""

from __future__ import annotations

import cv2
import numpy as np

from ozonav.exercises.camera import check_to_mm, homography


def my_to_mm(H, u, v):                    # the model solution of lessons/08c
    x, y, w = H @ [u, v, 1]
    return x / w, y / w


def test_right(capsys):
    assert check_to_mm(my_to_mm)
    assert capsys.readouterr().out.startswith("right:")


def test_forgotten_division_is_named(capsys):
    assert not check_to_mm(lambda H, u, v: tuple((H @ [u, v, 1])[:2]))
    assert "you forgot the division by w" in capsys.readouterr().out


def test_the_inverse_is_named(capsys):
    assert not check_to_mm(lambda H, u, v: my_to_mm(np.linalg.inv(H), u, v))
    assert "that is the inverse" in capsys.readouterr().out


def test_trivial_rejected(capsys):
    assert not check_to_mm(lambda H, u, v: (u, v))
    assert capsys.readouterr().out.startswith("not yet:")


def test_a_raising_starter_is_not_done(capsys):
    def starter(H, u, v):
        raise NotImplementedError
    assert not check_to_mm(starter)
    assert "not done yet" in capsys.readouterr().out


def test_the_checkers_homography_is_opencvs():
    # An independent method: OpenCV's own four-point homography.
    rng = np.random.default_rng(3)
    pixels = rng.uniform(0, 900, size=(4, 2)).astype(np.float32)
    mm = np.array([[0, 0], [450, 0], [450, 250], [0, 250]], np.float32)
    assert np.allclose(homography(pixels, mm), cv2.getPerspectiveTransform(pixels, mm), atol=1e-6)
