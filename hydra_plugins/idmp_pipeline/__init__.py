"""Hydra plugin shim: registers the pipeline's structured-config schema on Hydra start-up.

Hydra imports every module under the ``hydra_plugins`` namespace package when it starts, so tools that
compose ``conf/`` without importing the app -- DVC's ``dvc exp run -S`` writing ``params.yaml`` -- still
find ``pipeline_schema`` (the first entry of ``conf/config.yaml``'s defaults) and the resolvers used in
its ``hydra`` section.
"""

from hydra.plugins.search_path_plugin import SearchPathPlugin

import pipeline.config  # noqa: F401  (registers the schema in the ConfigStore)
import pipeline.runtime.rundir  # noqa: F401  (registers the run-dir resolvers)


class IdmpPipelineSearchPath(SearchPathPlugin):
    """A no-op search-path plugin: its only purpose is that Hydra's plugin scan imports this module."""

    def manipulate_search_path(self, search_path) -> None:  # noqa: D102
        return None
