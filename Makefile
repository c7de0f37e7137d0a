# Shortcuts for the wolfvla commands (the README's two commands need none of this).
PRESET ?= small
PY ?= .venv/bin/python

.PHONY: paper ablate robustness test
paper:  ## regenerate the paper's tables and figures from data/runs/$(PRESET)
	$(PY) -m wolfvla.cli paper --preset $(PRESET)
ablate:
	$(PY) -m wolfvla.cli ablate --preset $(PRESET)
robustness:
	$(PY) -m wolfvla.cli robustness --preset $(PRESET)
test:
	$(PY) -m pytest
