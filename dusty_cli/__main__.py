from dusty_cli.cli import main

main()
