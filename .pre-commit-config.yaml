# The same checks as .ci/run, before each commit: `pre-commit install` once (the lint extra has it).
# Local hooks run the ruff and mypy of the environment (pinned by requirements/dev.txt), so the
# versions are the lock's and nothing is fetched when a hook runs; configuration is in pyproject.toml.
repos:
  - repo: local
    hooks:
      - id: ruff-check
        name: ruff check
        entry: ruff check --fix --force-exclude
        language: system
        types: [python]
        files: &linted ^(solver|schemas|service|caging_cli|examples|docs/hooks)/  # as [tool.ruff] include
      - id: ruff-format
        name: ruff format
        entry: ruff format --force-exclude
        language: system
        types: [python]
        files: *linted
      - id: mypy
        name: mypy
        # The whole configured file set: mypy checks the packages as one program, not file by file.
        entry: mypy
        language: system
        types: [python]
        pass_filenames: false
