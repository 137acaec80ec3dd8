"""signcom_eval: scores the rendered signer with an independent pose estimator (docs/evaluation.md)."""
