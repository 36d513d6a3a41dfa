from roorient.cli.main import main

main()
