"""NLP machinery: problem data, stage models, transcriptions, solvers, scaling, solutions."""
