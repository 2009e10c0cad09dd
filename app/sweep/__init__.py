"""Sweeps: many simulated runs (fields x trees x seeds x flag schedules x tree parameters) on Dask.

``rowpilot sweep SPEC.yaml`` reads a spec (:mod:`.spec`), turns it into runs,
executes each as ``rowpilot sim --metrics`` would (:mod:`.tasks`) on a Dask
cluster (:mod:`.engine`), writes one row per run (:mod:`.results`) and a
table per field and tree (:mod:`.summary`), showing progress as it goes
(:mod:`.progress`).
"""
