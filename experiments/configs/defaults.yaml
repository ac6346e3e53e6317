# no overrides: the embedded defaults
{}
