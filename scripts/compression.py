"""The paper's compression test: build/yade-concrete -n -x scripts/compression.py --grade C25 [--law concrete|cohfrict|cpm] [--n N] ...
(see --help; also runs from a yade-batch table, columns = option names with _ for -)."""

from yade_concrete import cli

cli.main("compression")
