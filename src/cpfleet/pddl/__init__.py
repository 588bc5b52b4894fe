"""PDDL input and output: s-expressions, domains, problems."""
