#!/usr/bin/python3
"""Whether two sddt model files hold the same model: every field but the provenance (which
records how and when the model was made) equal, parameters to the bit. Prints True or False.

  bench/same_model.py A.json B.json
"""
import json
import sys

if len(sys.argv) != 3:
    sys.exit('usage: same_model.py A.json B.json')
a, b = (json.load(open(path)) for path in sys.argv[1:])
a.pop('provenance', None)
b.pop('provenance', None)
print(a == b)
