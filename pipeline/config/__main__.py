"""``python -m pipeline.config [PATH] [OVERRIDES...]``: write the composed configuration (``params.yaml``)."""

import sys

from pipeline.config.schema import dump_params

if __name__ == "__main__":
    dump_params(sys.argv[1] if len(sys.argv) > 1 else "params.yaml", sys.argv[2:])
