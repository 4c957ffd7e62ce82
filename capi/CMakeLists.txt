# placeholder: filled in below
