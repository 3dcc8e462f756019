# LASA handwriting shapes (data/lasa/<Shape>.mcap, 7 demonstrations each, metres): the schema's defaults
# (pipeline/config.py, DataConfig), which read every data/lasa/*.mcap with the /phantom topics.
