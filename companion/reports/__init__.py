"""Reports and drawing: the demo report and summary table, what the
companion did during a flight (`flight_monitor`), PNG maps (`render`).
May import: `companion.core`, Pillow; never `sim`, the shells or the runtime.
"""
