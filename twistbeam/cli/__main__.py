"""`python -m twistbeam.cli` = the `twistbeam` command."""

from twistbeam.cli import main

main()
