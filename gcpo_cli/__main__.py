"""``python -m gcpo_cli`` is the ``gcpo`` command."""

from gcpo_cli.cli import main

main()
