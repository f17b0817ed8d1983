"""Frequency-domain random response (seed 002): response spectra from frequency response
matrices, track PSDs and wheel time lags; RMS values and ride indices.

Modules
-------
:mod:`vbi.frequency.spectra`
    Temporal input PSD from the catalogue's spatial PSD, the wheels' input cross-spectral
    matrix (time lags, left/right coherence), response PSDs, RMS and band RMS (numpy only).
:mod:`vbi.frequency.linear_system`
    Frequency response ``H(f)`` of a linear vehicle on a rigid track from its matrices.
:mod:`vbi.frequency.state_space`
    Central-difference linearization of a Drake Diagram (``A, B, C, D``) and ``H(f)`` through
    the Schur form (the scenario-level route: :mod:`vbi.linearize`).
:mod:`vbi.frequency.ride`
    Sperling's ride index ``Wz`` and ISO 2631-1 frequency-weighted RMS from acceleration PSDs.
"""
