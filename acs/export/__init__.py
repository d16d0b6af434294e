"""From design to flight software: the discrete controller as data, C code, SIL.

:mod:`acs.export.discrete` builds the export data (pure), :mod:`acs.export.ccode` writes
C99 source text, :mod:`acs.export.sil` compiles it and flies it through ``ctypes``. Files
are written by :mod:`acs.io.export_file`. User guide: docs/flight-code.md.
"""
