from learn_hil.cli import main

main()
