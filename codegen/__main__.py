import sys

from .generate import main

main(*sys.argv[1:2])
