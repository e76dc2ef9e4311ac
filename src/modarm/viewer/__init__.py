"""Meshcat viewer: a loopback-only server, the robot scene, replays and offline HTML.

Submodules: :mod:`~modarm.viewer.server` (server process and client),
:mod:`~modarm.viewer.scene` (robot geometry, instance colours, frames and axes),
:mod:`~modarm.viewer.replay` (results file -> Meshcat animation),
:mod:`~modarm.viewer.show` (what ``modarm view`` draws, live or exported),
:mod:`~modarm.viewer.html` (self-contained HTML export, ``export_html``).
Import them directly; this package imports nothing heavy on its own.
"""
