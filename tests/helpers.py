"""Tiny analytic videos for MHV tests (the toy hand of :mod:`data_synth.toy`)."""

from data_synth.toy import HAND as INTEREST
from data_synth.toy import hand_on_path as moving_hand
from data_synth.toy import line

__all__ = ["INTEREST", "line", "moving_hand"]
