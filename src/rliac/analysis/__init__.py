"""From run tables to the paper's results: curves, summary and claims tables, figures."""
