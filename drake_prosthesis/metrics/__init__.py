"""Measures of a grasp: the Ferrari-Canny epsilon (``epsilon``) and the assessment of a
simulated grasp and lift (``assessment``). numpy only; no Drake systems."""
